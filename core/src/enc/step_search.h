// The searches' common moves: the grid of sample counts the step searches
// share (a fit depends on the count, not on the step, so steps searched on a
// common grid share their fits) and the hill-climb on the step index.
#pragma once
#include <algorithm>
#include <vector>

namespace gtri {

// Sample counts the step search may use: 4, then about 3 % apart.
inline int grid_next(int m) { return std::max(m + 1, int(double(m) * 1.03)); }
inline int grid_floor(int m) {
    int g = 4;
    while (grid_next(g) <= m) g = grid_next(g);
    return std::min(g, m);
}

// Hill-climb on the step index from q (updated) and its trial `cur`:
// moves by each stride in turn while a neighbour's trial is better.
// eval(q) is the trial of step q (nullptr: none); stop() ends the climb.
template <class Trial, class Eval, class Better, class Stop>
const Trial* climb_steps(int& q, const Trial* cur, const std::vector<int>& strides, Eval&& eval, Better&& better,
                         Stop&& stop) {
    for (int stride : strides) {
        for (bool moved = true; moved;) {
            moved = false;
            for (int d : {-stride, stride}) {
                const Trial* t = eval(q + d);
                if (stop()) return cur;
                if (t && better(t, cur)) {
                    cur = t;
                    q = std::clamp(q + d, 0, 255);
                    moved = true;
                    break;
                }
            }
        }
    }
    return cur;
}

}  // namespace gtri
