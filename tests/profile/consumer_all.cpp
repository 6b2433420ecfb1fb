// The four consumer TUs of tests/profile in one, for clang-tidy (ctest tidy:include): every
// header of include/sins/ is parsed and every template instantiated once, where four runs on the
// groups' TUs parsed the flight headers four times and the imu and truth headers two or three
// times (the analysis group includes all of them). The groups' instantiations do not overlap, and
// each helper has its group's name, so the files compile together.
#include "consumer_flight.cpp"  // NOLINT(bugprone-suspicious-include): the TUs, compiled as one on purpose
#include "consumer_imu.cpp"  // NOLINT(bugprone-suspicious-include): the TUs, compiled as one on purpose
#include "consumer_truth.cpp"  // NOLINT(bugprone-suspicious-include): the TUs, compiled as one on purpose
#include "consumer_analysis.cpp"  // NOLINT(bugprone-suspicious-include): the TUs, compiled as one on purpose
