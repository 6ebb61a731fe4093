// control_loop: a simulated 1 kHz controller on a learned stiffness model,
// through the C API of libstiffness (include/stiffness.h).
//
//   control_loop MODEL [--gains DIR] [--rate HZ] [--realtime]
//
// MODEL is the model.cbor or model.json that `stiffness learn` wrote. Every
// tick of the task's duration (t = tick / (rate * duration_s), t in [0, 1])
// the loop asks, for every link (s = the link's grid arm index), for Kp and
// Kv of both systems (stiffness_gains_at) and for the mean joint variables
// and their rate (stiffness_mean_at), as a real controller would before
// computing u = Kp (q_mean - q) - Kv dq.
//
// It proves three things, and exits 1 when one fails:
// - values: with --gains DIR (the folder `stiffness gains --model MODEL`
//   wrote), the gains at every grid point equal the exported NPY arrays to
//   1e-12 relative, and every tick's gains equal the bilinear interpolation
//   of the export to 1e-12 of the entry's size; the mean at every tick is the
//   bilinear interpolation of the mean at the grid points;
// - no allocation: a malloc-counting shim (malloc_count.c) sees zero
//   allocations and zero frees in the whole loop, and is shown to see the
//   library's allocations (an error message) beforehand;
// - latency: each call is timed with std::chrono::steady_clock; the
//   distribution (p50, p99, p99.9, max, in ns) is printed, with the clock's
//   own cost measured the same way.
//
// Without --realtime the loop runs as fast as it can (simulated time); with
// it, each tick waits for its slot of wall-clock time (sleep_until).
// Bad arguments or a file that is not a model: one `error:` line, exit 2.

#include <stiffness.h>

#include "malloc_count.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kRelTolerance = 1e-12;

// A failure of the input or the arguments: exit 2.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A check that did not hold: exit 1.
struct CheckFailed : std::runtime_error {
    using std::runtime_error::runtime_error;
};

std::string last_error() { return stiffness_last_error(); }

// A float64 array from an NPY file (format 1.0-3.0, '<f8', C order).
struct Npy {
    std::vector<std::size_t> shape;
    std::vector<double> values;
};

Npy read_npy(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw InputError("cannot open " + path);
    }
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto bad = [&](const std::string &why) { return InputError(path + ": " + why); };
    if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) {
        throw bad("not an NPY file");
    }
    const auto major = static_cast<unsigned char>(bytes[6]);
    std::size_t header_len = 0;
    std::size_t start = 0;
    if (major == 1) {
        header_len = static_cast<unsigned char>(bytes[8]) |
                     (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
        start = 10;
    } else if (major == 2 || major == 3) {
        if (bytes.size() < 12) {
            throw bad("truncated header");
        }
        for (int k = 3; k >= 0; --k) {
            header_len = (header_len << 8) | static_cast<unsigned char>(bytes[8 + k]);
        }
        start = 12;
    } else {
        throw bad("unknown NPY version " + std::to_string(major));
    }
    if (bytes.size() < start + header_len) {
        throw bad("truncated header");
    }
    const std::string header = bytes.substr(start, header_len);
    if (header.find("'descr': '<f8'") == std::string::npos) {
        throw bad("not float64 little-endian ('<f8')");
    }
    if (header.find("'fortran_order': False") == std::string::npos) {
        throw bad("not in C order");
    }
    const auto open = header.find("'shape': (");
    const auto close = header.find(')', open);
    if (open == std::string::npos || close == std::string::npos) {
        throw bad("no shape in the header");
    }
    Npy out;
    std::stringstream dims(header.substr(open + 10, close - open - 10));
    std::string item;
    std::size_t count = 1;
    while (std::getline(dims, item, ',')) {
        if (item.find_first_not_of(' ') == std::string::npos) {
            continue;
        }
        out.shape.push_back(static_cast<std::size_t>(std::stoull(item)));
        count *= out.shape.back();
    }
    const std::size_t data = start + header_len;
    if (bytes.size() != data + 8 * count) {
        throw bad("holds " + std::to_string(bytes.size() - data) + " data bytes, its shape needs " +
                  std::to_string(8 * count));
    }
    out.values.resize(count);
    std::memcpy(out.values.data(), bytes.data() + data, 8 * count);
    return out;
}

// The export of `stiffness gains`: axes and the four [nt, ns, 4, 4] arrays.
struct Export {
    std::vector<double> t, s;
    std::array<std::vector<double>, 4> parts;  // kp_t, kv_t, kp_s, kv_s
};

constexpr std::array<const char *, 4> kPartNames = {"kp_t", "kv_t", "kp_s", "kv_s"};

Export read_export(const std::string &dir, std::size_t nt, std::size_t ns) {
    Export e;
    const auto axis = [&](const char *name, std::size_t n) {
        Npy a = read_npy(dir + "/" + name + ".npy");
        if (a.shape != std::vector<std::size_t>{n}) {
            throw InputError(dir + "/" + name + ".npy: shape does not match the model's grid (" +
                             std::to_string(n) + " values)");
        }
        return a.values;
    };
    e.t = axis("t", nt);
    e.s = axis("s", ns);
    for (std::size_t p = 0; p < 4; ++p) {
        const std::string path = dir + "/" + kPartNames[p] + ".npy";
        Npy a = read_npy(path);
        if (a.shape != std::vector<std::size_t>{nt, ns, 4, 4}) {
            throw InputError(path + ": shape is not [" + std::to_string(nt) + ", " +
                             std::to_string(ns) + ", 4, 4]");
        }
        e.parts[p] = std::move(a.values);
    }
    return e;
}

const double *part_of(const StiffnessGains &g, std::size_t p) {
    switch (p) {
    case 0: return g.kp_t;
    case 1: return g.kv_t;
    case 2: return g.kp_s;
    default: return g.kv_s;
    }
}

// The interval of the increasing `axis` holding x and the weight of its
// upper end (as the library brackets).
void bracket(const std::vector<double> &axis, double x, std::size_t &i, double &w) {
    const std::size_t n = axis.size();
    if (n < 2) {
        i = 0;
        w = 0.0;
        return;
    }
    const auto upper = std::upper_bound(axis.begin(), axis.end(), x);
    std::size_t k = static_cast<std::size_t>(upper - axis.begin());
    k = k == 0 ? 0 : k - 1;
    i = std::min(k, n - 2);
    w = std::clamp((x - axis[i]) / (axis[i + 1] - axis[i]), 0.0, 1.0);
}

// Percentile (nearest rank) of sorted values.
double percentile(const std::vector<double> &sorted, double p) {
    if (sorted.empty()) {
        return 0.0;
    }
    const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(sorted.size())));
    return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

void print_latency(const char *name, std::vector<double> ns) {
    std::sort(ns.begin(), ns.end());
    std::printf("%-10s latency ns: p50 %.0f  p99 %.0f  p99.9 %.0f  max %.0f  (%zu calls)\n", name,
                percentile(ns, 50), percentile(ns, 99), percentile(ns, 99.9), ns.back(), ns.size());
}

struct Options {
    std::string model;
    std::string gains;
    double rate_hz = 1000.0;
    bool realtime = false;
};

Options parse(int argc, char **argv) {
    Options o;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        const auto value = [&]() -> std::string {
            if (k + 1 >= argc) {
                throw InputError(a + " needs a value");
            }
            return argv[++k];
        };
        if (a == "--gains") {
            o.gains = value();
        } else if (a == "--rate") {
            const std::string v = value();
            char *end = nullptr;
            o.rate_hz = std::strtod(v.c_str(), &end);
            if (end == v.c_str() || *end != '\0' || !(o.rate_hz >= 1.0 && o.rate_hz <= 100000.0)) {
                throw InputError("--rate " + v + ": expected a number of Hz in [1, 100000]");
            }
        } else if (a == "--realtime") {
            o.realtime = true;
        } else if (a == "-h" || a == "--help") {
            throw InputError("usage: control_loop MODEL [--gains DIR] [--rate HZ] [--realtime]");
        } else if (!a.empty() && a[0] == '-') {
            throw InputError("unknown option " + a +
                             " (usage: control_loop MODEL [--gains DIR] [--rate HZ] [--realtime])");
        } else if (o.model.empty()) {
            o.model = a;
        } else {
            throw InputError("more than one model file given: " + o.model + ", " + a);
        }
    }
    if (o.model.empty()) {
        throw InputError("no model file (usage: control_loop MODEL [--gains DIR] [--rate HZ] [--realtime])");
    }
    return o;
}

// Owns a model handle.
struct Model {
    StiffnessModel *handle = nullptr;
    explicit Model(const std::string &path) {
        if (stiffness_model_open(path.c_str(), &handle) != STIFFNESS_STATUS_OK) {
            throw InputError(last_error());
        }
    }
    ~Model() { stiffness_model_free(handle); }
    Model(const Model &) = delete;
    Model &operator=(const Model &) = delete;
};

void require(bool ok, const std::string &what) {
    if (!ok) {
        throw CheckFailed(what);
    }
}

int run(const Options &o) {
    Model model(o.model);
    StiffnessFacts facts{};
    require(stiffness_model_facts(model.handle, &facts) == STIFFNESS_STATUS_OK, last_error());
    std::vector<double> grid_t(facts.grid_t), grid_s(facts.grid_s);
    require(stiffness_model_grid_t(model.handle, grid_t.data(), grid_t.size()) == STIFFNESS_STATUS_OK,
            last_error());
    require(stiffness_model_grid_s(model.handle, grid_s.data(), grid_s.size()) == STIFFNESS_STATUS_OK,
            last_error());
    std::printf("model: %s: %zu links, %.3f s, grid %zu x %zu, horizon %s, terminal %s\n",
                o.model.c_str(), facts.links, facts.duration_s, facts.grid_t, facts.grid_s,
                facts.horizon_name, facts.terminal_name);
    const std::size_t nt = grid_t.size(), ns = grid_s.size();

    // 1. The grid points against the export of `stiffness gains`.
    Export ex;
    const bool checking = !o.gains.empty();
    if (checking) {
        ex = read_export(o.gains, nt, ns);
        require(ex.t == grid_t && ex.s == grid_s,
                o.gains + ": t.npy / s.npy differ from the model's grid");
        double worst = 0.0;
        for (std::size_t i = 0; i < nt; ++i) {
            for (std::size_t j = 0; j < ns; ++j) {
                StiffnessGains g;
                require(stiffness_gains_at(model.handle, grid_t[i], grid_s[j], &g) == STIFFNESS_STATUS_OK,
                        last_error());
                for (std::size_t p = 0; p < 4; ++p) {
                    const double *got = part_of(g, p);
                    const double *want = &ex.parts[p][(i * ns + j) * 16];
                    for (std::size_t k = 0; k < 16; ++k) {
                        const double diff = std::fabs(got[k] - want[k]);
                        const double size = std::max(std::fabs(got[k]), std::fabs(want[k]));
                        if (diff > kRelTolerance * size) {
                            char msg[256];
                            std::snprintf(msg, sizeof msg,
                                          "%s at grid point (%zu, %zu) entry (%zu, %zu): C API %.17g, "
                                          "stiffness gains %.17g",
                                          kPartNames[p], i, j, k / 4, k % 4, got[k], want[k]);
                            throw CheckFailed(msg);
                        }
                        if (size > 0) {
                            worst = std::max(worst, diff / size);
                        }
                    }
                }
            }
        }
        std::printf("grid check: %zu grid points x 64 gains equal %s/*.npy (largest relative "
                    "difference %.3g, tolerance %.0e)\n",
                    nt * ns, o.gains.c_str(), worst, kRelTolerance);
    }

    // The mean at the grid points, for the interpolation check in the loop.
    std::vector<StiffnessMean> grid_mean(nt * ns);
    for (std::size_t i = 0; i < nt; ++i) {
        for (std::size_t j = 0; j < ns; ++j) {
            require(stiffness_mean_at(model.handle, grid_t[i], grid_s[j], &grid_mean[i * ns + j]) ==
                        STIFFNESS_STATUS_OK,
                    last_error());
        }
    }

    // 2. The shim sees the library's allocations: an error allocates its message.
    const bool shim = malloc_count_available() != 0;
    if (shim) {
        StiffnessGains g;
        malloc_count_start();
        const StiffnessStatus st = stiffness_gains_at(model.handle, 2.0, 0.5, &g);
        unsigned long allocs = 0, frees = 0;
        malloc_count_stop(&allocs, &frees);
        require(st == STIFFNESS_STATUS_OUT_OF_RANGE, "t = 2 was not refused");
        require(allocs > 0, "the malloc-counting shim did not see the library allocate an error message");
    } else {
        std::printf("warning: no malloc-counting shim on this platform; allocations are not counted\n");
    }

    // 3. The loop. Everything it touches is allocated here, before it.
    const std::size_t ticks = static_cast<std::size_t>(std::floor(facts.duration_s * o.rate_hz)) + 1;
    const double ticks_per_unit = facts.duration_s * o.rate_hz;
    std::vector<double> lat_gains(ticks * ns), lat_mean(ticks * ns);
    std::vector<double> clock_cost(ticks * ns);
    double worst_gain = 0.0, worst_mean = 0.0;
    std::size_t failures = 0, first_bad_tick = 0, first_bad_link = 0;
    StiffnessStatus first_bad_status = STIFFNESS_STATUS_OK;
    double checksum = 0.0;

    const auto loop = [&](bool timed) {
        const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
        const auto start = Clock::now();
        for (std::size_t n = 0; n < ticks; ++n) {
            if (timed && o.realtime) {
                std::this_thread::sleep_until(start + period * static_cast<long long>(n));
            }
            const double t = std::min(1.0, static_cast<double>(n) / ticks_per_unit);
            for (std::size_t j = 0; j < ns; ++j) {
                const double s = grid_s[j];
                StiffnessGains g;
                StiffnessMean m;
                const auto a = Clock::now();
                const StiffnessStatus sg = stiffness_gains_at(model.handle, t, s, &g);
                const auto b = Clock::now();
                const StiffnessStatus sm = stiffness_mean_at(model.handle, t, s, &m);
                const auto c = Clock::now();
                const auto d = Clock::now();
                if (sg != STIFFNESS_STATUS_OK || sm != STIFFNESS_STATUS_OK) {
                    if (failures++ == 0) {
                        first_bad_tick = n;
                        first_bad_link = j;
                        first_bad_status = sg != STIFFNESS_STATUS_OK ? sg : sm;
                    }
                    continue;
                }
                if (!timed) {
                    continue;
                }
                lat_gains[n * ns + j] = std::chrono::duration<double, std::nano>(b - a).count();
                lat_mean[n * ns + j] = std::chrono::duration<double, std::nano>(c - b).count();
                clock_cost[n * ns + j] = std::chrono::duration<double, std::nano>(d - c).count();
                // What a controller would do with them (kept so that nothing is optimised away).
                checksum += g.kp_t[5] * m.q[1] + g.kv_t[5] * m.dq_dt[1];
                // The values, against the export and the grid mean (no allocation here).
                // s is link j's grid arm index: only t is interpolated.
                std::size_t i;
                double wt;
                bracket(grid_t, t, i, wt);
                const std::size_t i1 = std::min(i + 1, nt - 1);
                const std::size_t jj = j;
                const StiffnessMean &m0 = grid_mean[i * ns + jj];
                const StiffnessMean &m1 = grid_mean[i1 * ns + jj];
                for (std::size_t k = 0; k < 4; ++k) {
                    const double want_q = (1.0 - wt) * m0.q[k] + wt * m1.q[k];
                    const double want_r = (1.0 - wt) * m0.dq_dt[k] + wt * m1.dq_dt[k];
                    const double size_q = std::max(std::fabs(m0.q[k]), std::fabs(m1.q[k]));
                    const double size_r = std::max(std::fabs(m0.dq_dt[k]), std::fabs(m1.dq_dt[k]));
                    const double eq = std::fabs(m.q[k] - want_q), er = std::fabs(m.dq_dt[k] - want_r);
                    if (size_q > 0) worst_mean = std::max(worst_mean, eq / size_q);
                    if (size_r > 0) worst_mean = std::max(worst_mean, er / size_r);
                    if (eq > kRelTolerance * size_q || er > kRelTolerance * size_r) {
                        worst_mean = std::max(worst_mean, 1.0);
                    }
                }
                if (checking) {
                    for (std::size_t p = 0; p < 4; ++p) {
                        const double *got = part_of(g, p);
                        const double *lo = &ex.parts[p][(i * ns + jj) * 16];
                        const double *hi = &ex.parts[p][(i1 * ns + jj) * 16];
                        for (std::size_t k = 0; k < 16; ++k) {
                            const double want = (1.0 - wt) * lo[k] + wt * hi[k];
                            const double size = std::max(std::fabs(lo[k]), std::fabs(hi[k]));
                            const double diff = std::fabs(got[k] - want);
                            if (size > 0) worst_gain = std::max(worst_gain, diff / size);
                            if (diff > kRelTolerance * size) {
                                worst_gain = std::max(worst_gain, 1.0);
                            }
                        }
                    }
                }
            }
        }
    };

    loop(false);  // warm-up: caches, branch predictors, page faults
    unsigned long allocs = 0, frees = 0;
    malloc_count_start();
    const auto wall0 = Clock::now();
    loop(true);
    const auto wall1 = Clock::now();
    malloc_count_stop(&allocs, &frees);

    if (failures > 0) {
        char msg[256];
        std::snprintf(msg, sizeof msg, "%zu failed calls; first at tick %zu link %zu: %s", failures,
                      first_bad_tick, first_bad_link,
                      stiffness_status_name(static_cast<int32_t>(first_bad_status)));
        throw CheckFailed(msg);
    }
    std::printf("loop: %zu ticks at %.0f Hz%s x %zu links: %zu stiffness_gains_at + %zu stiffness_mean_at "
                "calls in %.3f s\n",
                ticks, o.rate_hz, o.realtime ? " (real time)" : " (simulated time)", ns, ticks * ns,
                ticks * ns, std::chrono::duration<double>(wall1 - wall0).count());
    if (shim) {
        std::printf("allocations in the loop: %lu (frees %lu)\n", allocs, frees);
        require(allocs == 0 && frees == 0, "the loop allocated or freed heap memory");
    }
    if (checking) {
        std::printf("loop check: every tick's gains equal the bilinear interpolation of the export "
                    "(largest difference %.3g of the entry's size, tolerance %.0e)\n",
                    worst_gain, kRelTolerance);
        require(worst_gain <= kRelTolerance, "a tick's gains differ from the export's interpolation");
    }
    std::printf("loop check: every tick's mean equals the interpolation of the grid mean (largest "
                "difference %.3g)\n",
                worst_mean);
    require(worst_mean <= kRelTolerance, "a tick's mean differs from the grid mean's interpolation");
    require(std::isfinite(checksum), "a non-finite gain or mean");

    print_latency("gains_at", lat_gains);
    print_latency("mean_at", lat_mean);
    print_latency("clock", clock_cost);
    std::printf("control loop: all checks passed\n");
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    try {
        return run(parse(argc, argv));
    } catch (const InputError &e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    } catch (const CheckFailed &e) {
        std::fprintf(stderr, "error: check failed: %s\n", e.what());
        return 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
