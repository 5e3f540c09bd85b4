// A reference A* on 2D/3D occupancy grids, for benchmarks/bench_search2d.py and
// benchmarks/bench_cpp_reference.py: the search of uavplan.search.kernel.grid.grid_astar
// written plainly in C++, to see what the compiled Python kernel costs against native code.
//
// The same search as the kernel: the moves in the order given by the input file, a
// diagonal allowed only when the end cells of every move in its bounding box are free,
// the open list ordered by (f = g + h, then smaller h, then first pushed), a queued cell
// reached more cheaply has its heap entry updated (a new push number), a cheaper cost
// counts only when lower by more than eps (relative), the goal tested when popped. So it
// should expand exactly the cells the kernel expands; the Python side checks that.
//
// Two open lists: "heap" (a binary heap, any costs) and "bucket" (4/6 neighbours with the
// manhattan heuristic: every g and h an integer; a first-in-first-out list per (f, h), as
// the kernel's bucket queue). Search state is allocated with calloc for every problem
// (large blocks come zeroed from the OS page by page, as the kernel's memory maps do)
// and that is counted in the time.
//
// Build:  g++ -O3 -march=native -ffp-contract=off -std=c++17 -o grid_astar grid_astar.cpp
// Run:    grid_astar INPUT heap|bucket      (INPUT is written by bench_cpp_reference.py)
//
// INPUT (text header, then raw bytes):
//   uavplan-grid 1
//   shape N0 N1 N2             (a 2D map has N2 = 1)
//   moves K                    then K lines: o0 o1 o2 cost need   (need: bit mask of moves)
//   heuristic H eps E          (H: 0 zero, 1 manhattan, 3 octile)
//   problems P                 then P lines: start goal   (flat C-order indices)
//   cells                      then N0*N1*N2 bytes, nonzero = blocked
// Output: one line per problem: cost (%.17g, inf if none) expansions seconds.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

const double C2 = std::sqrt(2.0) - 1.0;
const double C3 = std::sqrt(3.0) - std::sqrt(2.0);

struct Problem { int64_t start, goal; };

struct Input {
    int64_t n0 = 0, n1 = 0, n2 = 0;
    std::vector<int64_t> off0, off1, off2, delta, need;
    std::vector<double> cost;
    int hcode = 0;
    double eps = 0.0;
    std::vector<Problem> problems;
    std::vector<uint8_t> blocked;
};

[[noreturn]] void fail(const std::string& what) {
    std::cerr << "grid_astar: " << what << "\n";
    std::exit(2);
}

Input read_input(const char* path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) fail(std::string("cannot open ") + path);
    Input in;
    std::string word;
    int version = 0, k = 0, p = 0;
    f >> word >> version;
    if (word != "uavplan-grid" || version != 1) fail("not a uavplan-grid 1 file");
    f >> word >> in.n0 >> in.n1 >> in.n2;
    f >> word >> k;
    for (int m = 0; m < k; ++m) {
        int64_t a, b, c, need;
        double w;
        f >> a >> b >> c >> w >> need;
        in.off0.push_back(a); in.off1.push_back(b); in.off2.push_back(c);
        in.cost.push_back(w); in.need.push_back(need);
        in.delta.push_back(a * in.n1 * in.n2 + b * in.n2 + c);
    }
    f >> word >> in.hcode >> word >> in.eps;
    f >> word >> p;
    for (int i = 0; i < p; ++i) {
        Problem q;
        f >> q.start >> q.goal;
        in.problems.push_back(q);
    }
    f >> word;
    if (word != "cells" || !f) fail("malformed header");
    f.get();  // the newline after "cells"
    in.blocked.resize(static_cast<size_t>(in.n0 * in.n1 * in.n2));
    f.read(reinterpret_cast<char*>(in.blocked.data()), static_cast<std::streamsize>(in.blocked.size()));
    if (!f) fail("fewer cells than the shape says");
    return in;
}

inline double heuristic(int code, int64_t a0, int64_t a1, int64_t a2, int64_t b0, int64_t b1, int64_t b2) {
    if (code == 0) return 0.0;
    int64_t d0 = std::llabs(a0 - b0), d1 = std::llabs(a1 - b1), d2 = std::llabs(a2 - b2);
    if (code == 1) return static_cast<double>(d0 + d1 + d2);
    if (d0 < d1) std::swap(d0, d1);
    if (d1 < d2) std::swap(d1, d2);
    if (d0 < d1) std::swap(d0, d1);
    return static_cast<double>(d0) + C2 * static_cast<double>(d1) + C3 * static_cast<double>(d2);
}

struct Row { double g, h, seq; int64_t cell; };

inline bool before(const Row& a, const Row& b) {
    double fa = a.g + a.h, fb = b.g + b.h;
    if (fa != fb) return fa < fb;
    if (a.h != b.h) return a.h < b.h;
    return a.seq < b.seq;
}

struct Result { double cost; int64_t expanded; };

// The map and moves as plain pointers (restrict: the search state never aliases them, so
// the compiler keeps them in registers although uint8_t stores may alias anything).
struct Grid {
    int64_t n0, n1, n2, s0, s1;
    size_t k;
    const uint8_t* __restrict blocked;
    const int64_t* __restrict off0;
    const int64_t* __restrict off1;
    const int64_t* __restrict off2;
    const int64_t* __restrict delta;
    const int64_t* __restrict need;
    const double* __restrict cost;
    int hcode;
    double eps;
    explicit Grid(const Input& in)
        : n0(in.n0), n1(in.n1), n2(in.n2), s0(in.n1 * in.n2), s1(in.n2), k(in.delta.size()),
          blocked(in.blocked.data()), off0(in.off0.data()), off1(in.off1.data()), off2(in.off2.data()),
          delta(in.delta.data()), need(in.need.data()), cost(in.cost.data()), hcode(in.hcode), eps(in.eps) {}
};

// The allowed moves of `node` as a bit mask (bit m: the end of move m is inside and free).
inline uint64_t free_moves(const Grid& in, int64_t node, int64_t c0, int64_t c1, int64_t c2) {
    uint64_t free = 0;
    if (0 < c0 && c0 < in.n0 - 1 && 0 < c1 && c1 < in.n1 - 1 && (in.n2 == 1 || (0 < c2 && c2 < in.n2 - 1))) {
        for (size_t m = 0; m < in.k; ++m)
            if (in.blocked[node + in.delta[m]] == 0) free |= uint64_t(1) << m;
    } else {
        for (size_t m = 0; m < in.k; ++m) {
            int64_t o0 = c0 + in.off0[m], o1 = c1 + in.off1[m], o2 = c2 + in.off2[m];
            if (0 <= o0 && o0 < in.n0 && 0 <= o1 && o1 < in.n1 && 0 <= o2 && o2 < in.n2 &&
                in.blocked[node + in.delta[m]] == 0)
                free |= uint64_t(1) << m;
        }
    }
    return free;
}

inline void coords(const Grid& in, int64_t node, int64_t& c0, int64_t& c1, int64_t& c2) {
    c0 = node / in.s0; c1 = (node - c0 * in.s0) / in.s1; c2 = node - c0 * in.s0 - c1 * in.s1;
}

// The open lists. Each gives push(cell, g, h): queue a cell reached at cost g (a cell already
// queued has its entry updated), and pop(cell, g): take the first entry off (false when empty).

// Binary heap of rows, with pos[cell] = row + 1 (0: not queued) for updates in place; a new
// or updated entry gets the next push number.
struct HeapQueue {
    std::vector<Row> rows;
    int32_t* pos;
    double seq = 0.0;
    explicit HeapQueue(size_t n) : pos(static_cast<int32_t*>(std::calloc(n, sizeof(int32_t)))) {
        if (!pos) fail("out of memory");
        rows.reserve(4096);
    }
    ~HeapQueue() { std::free(pos); }
    void put(size_t i, const Row& r) { rows[i] = r; pos[r.cell] = static_cast<int32_t>(i + 1); }
    size_t sift_up(size_t i, const Row& r) {
        while (i > 0) {
            size_t up = (i - 1) >> 1;
            if (!before(r, rows[up])) break;
            put(i, rows[up]);
            i = up;
        }
        put(i, r);
        return i;
    }
    void sift_down(size_t i, size_t n, const Row& r) {
        while (true) {
            size_t c = 2 * i + 1;
            if (c >= n) break;
            if (c + 1 < n && before(rows[c + 1], rows[c])) ++c;
            if (!before(rows[c], r)) break;
            put(i, rows[c]);
            i = c;
        }
        put(i, r);
    }
    void push(int64_t cell, double g, double h) {
        const Row r{g, h, seq, cell};
        seq += 1.0;
        if (pos[cell] > 0) {
            const size_t i = static_cast<size_t>(pos[cell] - 1);
            if (sift_up(i, r) == i) sift_down(i, rows.size(), r);
        } else {
            rows.push_back(r);
            sift_up(rows.size() - 1, r);
        }
    }
    bool pop(int64_t& cell, double& g) {
        if (rows.empty()) return false;
        const Row top = rows[0];
        pos[top.cell] = 0;
        const size_t last = rows.size() - 1;
        if (last > 0) sift_down(0, last, rows[last]);
        rows.pop_back();
        cell = top.cell;
        g = top.g;
        return true;
    }
};

// Unit costs and an integer, consistent heuristic: a step adds 0, 1 or 2 to f, so a ring
// of 4 f levels, each an array of first-in-first-out lists indexed by h.
struct BucketQueue {
    static constexpr int64_t levels = 4;
    const int64_t width;
    int64_t f_now;
    std::vector<int64_t> head, tail, lowest, count;
    std::vector<int64_t> pool_cell, pool_next;  // entries: cell, next (-1: end)
    int64_t free_row = -1, size = 0;
    BucketQueue(const Grid& in, double h_start)
        : width(in.n0 + in.n1 + in.n2 - 2), f_now(static_cast<int64_t>(h_start)), head(levels * width, -1),
          tail(levels * width, -1), lowest(levels, width), count(levels, 0) {
        pool_cell.reserve(4096); pool_next.reserve(4096);
    }
    void push(int64_t cell, double g, double h_real) {
        const int64_t h = static_cast<int64_t>(h_real), f = static_cast<int64_t>(g) + h;
        int64_t e = free_row;
        if (e >= 0) { free_row = pool_next[e]; pool_cell[e] = cell; pool_next[e] = -1; }
        else { e = static_cast<int64_t>(pool_cell.size()); pool_cell.push_back(cell); pool_next.push_back(-1); }
        const int64_t lv = f % levels, key = lv * width + h;
        if (tail[key] < 0) head[key] = e; else pool_next[tail[key]] = e;
        tail[key] = e;
        ++count[lv];
        if (h < lowest[lv]) lowest[lv] = h;
        ++size;
    }
    bool pop(int64_t& cell, double& g) {
        if (size == 0) return false;
        int64_t lv = f_now % levels;
        while (count[lv] == 0) { ++f_now; lv = f_now % levels; }
        int64_t h = lowest[lv], key = lv * width + h;
        while (head[key] < 0) { ++h; ++key; }
        const int64_t e = head[key];
        head[key] = pool_next[e];
        if (head[key] < 0) tail[key] = -1;
        --count[lv];
        lowest[lv] = count[lv] > 0 ? h : width;
        pool_next[e] = free_row;
        free_row = e;
        --size;
        cell = pool_cell[e];
        g = static_cast<double>(f_now - h);
        return true;
    }
};

// The search, written once for both open lists.
template <class Queue>
Result astar(const Grid& in, Queue& queue, int64_t start, int64_t goal, int64_t gq0, int64_t gq1, int64_t gq2,
             double h_start) {
    const size_t n = static_cast<size_t>(in.n0 * in.n1 * in.n2);
    double* __restrict g = static_cast<double*>(std::calloc(n, sizeof(double)));
    uint8_t* __restrict seen = static_cast<uint8_t*>(std::calloc(n, 1));  // the parent move + 1 (255: start)
    if (!g || !seen) fail("out of memory");
    queue.push(start, 0.0, h_start);
    seen[start] = 255;
    int64_t expanded = 0, node = 0;
    double gi = 0.0;
    Result out{INFINITY, 0};
    const size_t k = in.k;
    while (queue.pop(node, gi)) {
        if (gi > g[node]) continue;  // stale
        ++expanded;
        if (node == goal) { out.cost = g[node]; break; }
        int64_t c0, c1, c2;
        coords(in, node, c0, c1, c2);
        const uint64_t free = free_moves(in, node, c0, c1, c2);
        for (size_t m = 0; m < k; ++m) {
            const uint64_t need = static_cast<uint64_t>(in.need[m]);
            if ((free & need) != need) continue;
            const int64_t other = node + in.delta[m];
            const double new_g = gi + in.cost[m];
            if (seen[other] != 0) {
                if (!(new_g < g[other] - in.eps * new_g)) continue;
            }
            g[other] = new_g;
            seen[other] = static_cast<uint8_t>(m + 1);
            queue.push(other, new_g, heuristic(in.hcode, c0 + in.off0[m], c1 + in.off1[m], c2 + in.off2[m],
                                               gq0, gq1, gq2));
        }
    }
    out.expanded = expanded;
    std::free(g); std::free(seen);
    return out;
}

Result search(const Input& input, const std::string& kind, int64_t start, int64_t goal) {
    const Grid in(input);
    int64_t gq0, gq1, gq2, q0, q1, q2;
    coords(in, goal, gq0, gq1, gq2);
    coords(in, start, q0, q1, q2);
    const double h_start = heuristic(in.hcode, q0, q1, q2, gq0, gq1, gq2);
    if (kind == "heap") {
        HeapQueue queue(input.blocked.size());
        return astar(in, queue, start, goal, gq0, gq1, gq2, h_start);
    }
    BucketQueue queue(in, h_start);
    return astar(in, queue, start, goal, gq0, gq1, gq2, h_start);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) fail("usage: grid_astar INPUT heap|bucket");
    const std::string queue = argv[2];
    if (queue != "heap" && queue != "bucket") fail("the queue is heap or bucket");
    const Input in = read_input(argv[1]);
    if (in.delta.size() > 63) fail("at most 63 moves");
    std::ostringstream out;
    for (const Problem& p : in.problems) {
        const auto t0 = std::chrono::steady_clock::now();
        const Result r = search(in, queue, p.start, p.goal);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        char line[96];
        std::snprintf(line, sizeof line, "%.17g %lld %.9g\n", r.cost, static_cast<long long>(r.expanded), seconds);
        out << line;
    }
    std::cout << out.str();
    return 0;
}
