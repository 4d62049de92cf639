// Catch2 v2's main(), compiled once into fdem_catch_main and linked into every test executable.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
