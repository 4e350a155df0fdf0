#include "observe/equilibrium_sampler.hpp"

#include <algorithm>
#include <cmath>

#include "observe/velocity_moments.hpp"

namespace hardshock {

void EquilibriumSampler::execute(Simulation& sim) {
  next_ += interval_;
  sample(sim);
}

void EquilibriumSampler::sample(const Simulation& sim) {
  const auto& d = sim.disks();
  if (d.empty()) return;
  const PeculiarSums p = peculiar_sums(d);
  sum_t_ += 0.5 * p.s2 / p.n;
  sum_u2_ += p.s2;
  sum_u4_ += p.s4;
  count_ += p.n;
  max_p_ = std::max(max_p_, std::hypot(p.ux, p.uy));
  ++samples_;
}

}  // namespace hardshock
