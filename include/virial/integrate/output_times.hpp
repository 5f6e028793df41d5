// When snapshots are due: TimeOfFirstSnapshot and every TimeBetSnapshot after it, or
// the times of an output list (one per line, as in GADGET), plus one at TimeMax unless
// one is due there already. Times before TimeBegin are dropped.
#pragma once
#include <string>
#include <vector>

namespace virial {

class ParameterSet;

std::vector<double> snapshot_times(const ParameterSet& params);
// Reads an output list: one number per line, '%' or '#' comments; throws InputError.
std::vector<double> read_output_list(const std::string& path);

}  // namespace virial
