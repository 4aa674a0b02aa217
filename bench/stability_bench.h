// `dtvr-bench stability`: the failure cases of half-angle slicing, swept.
#pragma once

namespace dtvr {
int run_stability_bench(int argc, char** argv);
}
