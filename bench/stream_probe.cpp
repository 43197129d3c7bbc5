// Where a .gtri file's bits go: the container (header, names, metadata,
// chunk framing), each payload section as the decoder reads it, and the
// texture and palette layers. One CSV line: file,container,positions,
// connectivity,sharp_edges,coefficients,lines,texture,palette (bits).
// gtri_stream_probe FILE.gtri
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include "common/planes.h"
#include "format/container.h"
#include "format/payload.h"

using namespace gtri;

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s FILE.gtri\n", argv[0]);
        return 2;
    }
    std::ifstream f(argv[1], std::ios::binary);
    const std::vector<uint8_t> file((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    Container c;
    Status s = parse_container(file.data(), file.size(), c);
    if (s) {
        const PlaneLayout L = plan_layout(int(c.header.width), int(c.header.height), c.header.channels, -1);
        Payload p;
        TriMesh mesh;
        s = read_payload(c.payload, c.payload_size, c.header.version, L.grid_w, L.grid_h, L.channels, p, mesh);
        if (s) {
            const Payload::ReadBits& b = p.read_bits;
            const size_t sections = b.positions + b.connectivity + b.sharp_edges + b.coefficients + b.lines;
            const size_t payload = 8 * c.payload_size, texture = 8 * c.texture_size, palette = 8 * c.palette_size;
            std::printf("%zu,%zu,%zu,%zu,%zu,%zu,%zu,%zu,%zu\n", 8 * file.size(),
                        8 * file.size() - payload - texture - palette,
                        b.positions + (payload > sections ? payload - sections : 0), b.connectivity, b.sharp_edges,
                        b.coefficients, b.lines, texture, palette);
            return 0;
        }
    }
    std::fprintf(stderr, "%s: %s\n", argv[1], s.message.c_str());
    return 1;
}
