// sstruct.h from C++: the header compiles as C++17 (extern "C" linkage, no C-only constructs)
// and the library links and runs from a C++ translation unit. Uses RAII around the handle, as
// a C++ caller would. Run by tests/c_programs.rs; prints "key value" lines.
#include "sstruct.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace {

struct Free {
    void operator()(SstructModel *m) const { sstruct_free(m); }
};
using Model = std::unique_ptr<SstructModel, Free>;

bool ok(const Model &m, int code, const char *what)
{
    if (code != SSTRUCT_OK) {
        std::fprintf(stderr, "%s failed (%d): %s\n", what, code, sstruct_last_error(m.get()));
        return false;
    }
    return true;
}

}  // namespace

int main()
{
    Model m(sstruct_new(6));
    if (!m) {
        return 1;
    }
    // a 1 N downward tip load from the start, then hold it for 0.1 s
    if (!ok(m, sstruct_set(m.get(), "T_r", 1.0), "set T_r") ||
        !ok(m, sstruct_initialize(m.get()), "initialize")) {
        return 1;
    }
    for (int k = 1; k <= 100; ++k) {
        if (!ok(m, sstruct_step_to(m.get(), k * 1e-3), "step_to")) {
            return 1;
        }
    }
    std::size_t n = 0;
    if (!ok(m, sstruct_array_len(m.get(), "alpha", &n), "array_len")) {
        return 1;
    }
    std::vector<double> alpha(n);
    if (!ok(m, sstruct_get_array(m.get(), "alpha", alpha.data(), alpha.size()), "get_array")) {
        return 1;
    }
    double y_tip = NAN;
    if (!ok(m, sstruct_get(m.get(), "y_tip", &y_tip), "get y_tip")) {
        return 1;
    }
    Model copy(sstruct_clone(m.get()));
    double y_copy = NAN;
    if (!copy || !ok(copy, sstruct_get(copy.get(), "y_tip", &y_copy), "get copy")) {
        return 1;
    }
    std::printf("version %s\n", sstruct_version());
    std::printf("n_links %zu\n", sstruct_n_links(m.get()));
    std::printf("n_alpha %zu\n", n);
    std::printf("time %.17g\n", sstruct_time(m.get()));
    std::printf("y_tip %.17g\n", y_tip);
    std::printf("y_tip_clone %.17g\n", y_copy);
    for (std::size_t i = 0; i < n; ++i) {
        std::printf("alpha_%zu %.17g\n", i + 1, alpha[i]);
    }
    return 0;
}
