// `dtvr-bench compare A.exr B.exr`: how far apart two rendered images are.
#pragma once

namespace dtvr {
int run_compare_images(int argc, char** argv);
}
