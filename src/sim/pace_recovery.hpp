// The regular pace after a push (issue 6's definition, issue 14 item 4), for any trace whose rows carry `time`
// and the ground-truth `com` (LoopRow, TraceRow):
//   nominal amplitude  the mean half peak-to-peak lateral CoM over each gait cycle [e_i, e_{i+2}) that lies
//                      between 1 s and the push
//   regular from e_i   the three steps from the exchange e_i on each last step_duration ± 10 ms and sway within
//                      20 % of the nominal amplitude
//   recovery time      the first such e_i at or after the push, minus the push time; −1 after a fall, without
//                      steps before the push, or when the pace never comes back
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace naowalk::sim {

struct PaceRecovery {
  double nominal_amplitude_m = 0.0;
  double recovery_time_s = -1.0;
};

template <class Row>
PaceRecovery paceRecovery(const std::vector<double>& e, const std::vector<Row>& trace, double push_time,
                          double step_duration, bool fell) {
  PaceRecovery out;
  const std::size_t n = e.size();
  auto amplitude = [&](std::size_t i) {  // over [e_i, e_{i+2})
    double lo = 1e9, hi = -1e9;
    for (const Row& r : trace)
      if (r.time >= e[i] && r.time < e[i + 2]) {
        lo = std::min(lo, r.com.y());
        hi = std::max(hi, r.com.y());
      }
    return hi >= lo ? 0.5 * (hi - lo) : 0.0;
  };
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i + 2 < n; ++i)
    if (e[i] >= 1.0 && e[i + 2] <= push_time + 1e-9) {
      sum += amplitude(i);
      ++count;
    }
  out.nominal_amplitude_m = count > 0 ? sum / count : 0.0;
  if (fell || count == 0) return out;
  for (std::size_t i = 0; i + 4 < n; ++i) {
    if (e[i] < push_time - 1e-9) continue;
    bool regular = true;
    for (std::size_t j = i; j < i + 3 && regular; ++j)
      regular = std::fabs(e[j + 1] - e[j] - step_duration) <= 0.010 + 1e-9 &&
                std::fabs(amplitude(j) - out.nominal_amplitude_m) <= 0.2 * out.nominal_amplitude_m;
    if (regular) {
      out.recovery_time_s = e[i] - push_time;
      break;
    }
  }
  return out;
}

}  // namespace naowalk::sim
