// `dtvr-bench error-target`: does quality.error_target deliver what it promises?
#pragma once
#include "bench/bench_command.h"

namespace dtvr {
BenchCommand error_target_bench_command();
}
