#pragma once
// A number for "unstable": transverse (y) density structure in the relaxation zone.
// At each sample, disks between the piston face and the shock front are binned into cells of
// strip_width x cell_height (piston frame). For every strip of the zone, the density along y
// is compared with its strip mean:
//   excess variance  = var_y(c) / mean(c)^2 - S0(eta) / mean(c), averaged over the zone's
//                      strips: 0 for a uniform hard-disk fluid, whose count fluctuations in
//                      cells much larger than d are S0 times Poisson, with S0 = kT dn/dp =
//                      (1 - eta)^3 / (1 + eta) from Helfand's EOS at the strip's eta;
//   power spectrum   = |DFT_y((c - mean)/mean)|^2 per mode k = 1..ny/2, averaged over strips;
//   dominant wavelength = Ly / k* at the spectral peak (lambda1).
// Density fingers and convective rolls raise the excess variance far above its statistical
// noise; a stable planar shock keeps it near zero.
#include <span>
#include <vector>

#include "engine/simulation.hpp"

namespace hardshock {

struct TransverseRecord {
  std::vector<double> excess_variance;      ///< [sample]
  std::vector<double> dominant_wavelength;  ///< [sample] (lambda1), NaN if no zone
  std::vector<double> zone_width;           ///< [sample] piston-to-front distance (lambda1)
  std::vector<double> spectrum;             ///< [sample][mode], modes k = 1..ny/2
  std::size_t modes = 0;
  template <class Ar>
  void serialize(Ar& ar) {  // checkpoints (io/archive.hpp)
    ar(excess_variance, dominant_wavelength, zone_width, spectrum, modes);
  }
};

/// One strip's excess variance from its cell counts c_j along y: var(c) / mean^2 - S0(eta) /
/// mean, the population variance over the cells, eta = mean * eta_per_disk_in_cell (at most
/// 0.9), S0 = theory::helfand_s0. NaN if mean < 1 (too few disks: the strip is not used).
/// Its expectation for independent disks is -S0 / (disks in the strip), not 0: the variance
/// about the strip's own mean misses one of the cells' degrees of freedom. Cells of side L see
/// a hard-disk fluid's boundary too: about +(d/L) S0/mean at eta = 0.25 (tests/observe).
double transverse_excess_variance(std::span<const double> counts, double eta_per_disk_in_cell);

/// The DFT along y of add_transverse_spectrum with its phases tabulated: the same cos and sin
/// of 2 pi m j / ny (the same expression, so the same doubles), computed once per geometry
/// instead of once per strip and sample (they were a fifth of a weak shock's run time).
class TransverseDft {
 public:
  TransverseDft() = default;
  TransverseDft(std::size_t ny, std::size_t modes);
  /// add_transverse_spectrum for counts.size() == ny and spectrum.size() == modes.
  void add_spectrum(std::span<const double> counts, std::span<double> spectrum) const;

 private:
  std::size_t ny_ = 0, modes_ = 0;
  std::vector<double> cos_, sin_;  // [mode - 1][j]
};

/// Adds one strip's power spectrum |DFT_y((c - mean) / mean)|^2 / ny^2, modes k = 1..ny/2, to
/// spectrum[k - 1] (ny = counts.size(), spectrum.size() = ny / 2).
void add_transverse_spectrum(std::span<const double> counts, std::span<double> spectrum);

/// 1-based mode k of the largest finite entry (first one on ties); 0 if none.
std::size_t peak_mode(std::span<const double> spectrum);

class TransverseSampler : public SystemEvent {
 public:
  TransverseSampler(double t0, double dt, std::size_t samples, double strip_width,
                    double cell_height, double lx, double ly, double piston_speed, double min_count,
                    double eta_per_disk_in_cell);
  double next_time() const override;
  void execute(Simulation& sim) override;
  TransverseRecord take() { return std::move(rec_); }
  /// Checkpoints: the progress and record (the rest is the constructor's, or scratch).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(next_, rec_);
  }

 private:
  double t0_, dt_, w_, ly_, up_, min_count_, eta_per_disk_;
  std::size_t samples_, next_ = 0, strips_, ny_;
  TransverseRecord rec_;
  std::vector<double> cells_, strip_u_, strip_n_;
  TransverseDft dft_;
};

}  // namespace hardshock
