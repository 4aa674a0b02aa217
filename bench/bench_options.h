// The "--name value" options of a dtvr-bench command (argv[1] is the command): every
// option takes one value; a name without one is an error.
#pragma once
#include <string>

#include "host/core/error.h"

namespace dtvr {

template <typename Handle>
void for_each_option(int argc, char** argv, Handle handle) {
  for (int i = 2; i < argc; ++i) {
    const std::string name = argv[i];
    if (i + 1 >= argc) throw Error(name + ": missing value");
    handle(name, std::string(argv[++i]));
  }
}

}  // namespace dtvr
