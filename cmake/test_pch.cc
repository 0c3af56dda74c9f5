// Compiled once to make the precompiled header that every test executable reuses
// (cmake/sonarfleet.cmake, sf_test_pch).
