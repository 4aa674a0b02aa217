// `dtvr-bench error-target`: does quality.error_target deliver what it promises?
#pragma once

namespace dtvr {
int run_error_target_bench(int argc, char** argv);
}
