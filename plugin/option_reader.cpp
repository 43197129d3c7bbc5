#include "option_reader.h"

#include <OpenImageIO/strutil.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace gtri_plugin {
using namespace OIIO;

bool parse_number(const std::string& text, double& value) {
    const char* s = text.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s, &end);
    if (end == s || errno == ERANGE) return false;
    while (*end == ' ' || *end == '\t') ++end;
    if (*end != '\0' || !std::isfinite(v)) return false;
    value = v;
    return true;
}

bool number_of(const ParamValue& p, double& value) {
    const TypeDesc t = p.type();
    if (t.aggregate != TypeDesc::SCALAR || t.arraylen != 0) return false;
    switch (t.basetype) {
    case TypeDesc::STRING: return parse_number(p.get_string(), value);
    case TypeDesc::INT32:
    case TypeDesc::UINT32:
    case TypeDesc::INT16:
    case TypeDesc::UINT16:
    case TypeDesc::INT8:
    case TypeDesc::UINT8:
    case TypeDesc::INT64: value = double(p.get_int()); return true;
    case TypeDesc::FLOAT:
    case TypeDesc::DOUBLE:
    case TypeDesc::HALF: value = double(p.get_float()); return std::isfinite(value);
    default: return false;
    }
}

std::string text_of(const ParamValue& p) { return Strutil::strip(p.get_string()); }

bool OptionReader::fail(std::string message) {
    error = "gtri: " + std::move(message);
    return false;
}

bool OptionReader::number(const char* name, double lo, double hi, bool integral, double& value, const char* range) {
    const ParamValue* p = find(name);
    if (!p) return true;
    double v = 0;
    if (!number_of(*p, v) || v < lo || v > hi || (integral && v != std::floor(v)))
        return fail(Strutil::fmt::format("{} must be {}, not \"{}\"", name, range, text_of(*p)));
    value = v;
    return true;
}

bool OptionReader::choice(const char* name, std::initializer_list<const char*> choices, std::string& value,
                          const char* what) {
    const ParamValue* p = find(name);
    if (!p) return true;
    const std::string s = text_of(*p);
    for (const char* c : choices)
        if (Strutil::iequals(s, c)) {
            value = c;
            return true;
        }
    return fail(Strutil::fmt::format("{} must be {}, not \"{}\"", name, what, s));
}

bool OptionReader::on_off(const char* name, bool& value) {
    std::string s;
    if (!choice(name, {"on", "off", "1", "0"}, s, "\"on\" or \"off\" (or 1 / 0)")) return false;
    if (!s.empty()) value = s == "on" || s == "1";
    return true;
}

}  // namespace gtri_plugin
