// Catch2 entry point for dtvr_tests.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
