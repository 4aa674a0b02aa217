// `dtvr-bench accuracy`: what each quality setting costs and what it buys.
#pragma once

namespace dtvr {
int run_accuracy_bench(int argc, char** argv);
}
