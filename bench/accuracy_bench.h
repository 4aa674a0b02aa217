// `dtvr-bench accuracy`: what each quality setting costs and what it buys.
#pragma once
#include "bench/bench_command.h"

namespace dtvr {
BenchCommand accuracy_bench_command();
}
