// `dtvr-bench stability`: the failure cases of half-angle slicing, swept.
#pragma once
#include "bench/bench_command.h"

namespace dtvr {
BenchCommand stability_bench_command();
}
