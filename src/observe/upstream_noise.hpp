#pragma once
// Observable "upstream_noise" (shock scenario): do the upstream density fluctuations seed the
// fingers? (issue 15, sec. 2; the continuum work attributes the patterns to them.)
//
// Per realization, transverse density spectra of three regions, each the mean over strips of
// width w (sampling.strip_width) of |DFT_y((c - mean)/mean)|^2 / ny^2 per mode k = 1..ny/2,
// c the disk counts in ny cells of height Ly/ny (ny = floor(Ly / sampling.grid_cell), as the
// transverse sampler):
//   initial  the whole gas at the piston start (all of it is upstream then), lab frame;
//   ahead    the gas just ahead of the front, [front + gap, front + gap + depth] from the
//            piston face, averaged over the frames of the late third of the run;
//   zone     the relaxation zone [piston, front], over the same frames: the fingers.
// The upstream spectra are given as structure factors, S(k) = the mean over strips of the
// strip's power x its disk count (each strip's own count: a mean count would bias S by
// 1 + var(N)/N^2): exactly 1 in expectation for independent (Poisson) disks, S0(eta) = (1 - eta)^3
// / (1 + eta) (theory::helfand_s0) for a hard-disk fluid at wavelengths much longer than d. The
// zone spectrum stays a relative power (its density is not uniform along x). Frames every
// observe.upstream_noise.interval from the piston start; the front is that of the piston-frame
// strip profile (observe/shock_front). Ensemble: mean and SE per mode of the three spectra and
// every realization's spectra (for correlations across realizations, realization by realization).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "observe/exact_moments.hpp"
#include "observe/observable.hpp"
#include "observe/sampled_observable.hpp"

namespace hardshock {

/// A region's transverse spectrum: the mean over its strips (each with at least `min_count`
/// disks) of add_transverse_spectrum, and the mean disks per strip; from disks binned into
/// `strips` x ny cells (counts[strip * ny + j]).
struct RegionSpectrum {
  std::vector<double> power;      ///< per mode k = 1..ny/2 (NaN if no strip qualified)
  std::vector<double> structure;  ///< S(k): the mean over strips of N_strip x its power
  double mean_count = 0;          ///< disks per strip, over the strips used
  std::size_t strips = 0;         ///< strips used
};
RegionSpectrum region_spectrum(const std::vector<double>& counts, std::size_t ny,
                               std::size_t strip_begin, std::size_t strip_end, double min_count);

class UpstreamNoise : public ObservableOf<UpstreamNoise>, public SystemEvent {
 public:
  static constexpr const char* kName = "upstream_noise";
  struct Options {
    double strip;         ///< strip width (lambda1)
    double cell;          ///< sampling.grid_cell (lambda1): ny = max(2, floor(Ly / cell))
    double interval;      ///< tau1 between frames
    double gap, depth;    ///< the 'ahead' region (lambda1 beyond the front)
    double piston_speed;  ///< u_rms1
    double number_density;
  };
  UpstreamNoise(const ObservableSetup& setup, const Options& o);

  SystemEvent* system_event() override { return this; }
  double next_time() const override;
  void execute(Simulation& sim) override;
  void finish(const Simulation& sim) override;
  void scalars(ObservableScalars& out) const override;
  void merge_same(const UpstreamNoise& o);
  void write(io::h5::Group& group) const override;
  void read(const io::h5::Group& group) override;
  void summarize(nlohmann::json& summary) const override;

  std::size_t modes() const { return ny_ / 2; }
  /// One realization's spectra (initial and ahead as S(k), zone as relative power).
  struct Spectra {
    std::vector<double> initial, ahead, zone;
    double ahead_frames = 0, zone_frames = 0;
    template <class Ar>
    void serialize(Ar& ar) {
      ar(initial, ahead, zone, ahead_frames, zone_frames);
    }
  };
  const Spectra& mine() const { return mine_; }
  /// Builds the spectra of a configuration at time t (tests): x_piston the piston face.
  void take(const std::vector<Disk>& disks, double x_piston, double t);
  template <class Ar>
  void serialize(Ar& ar);  // the whole state (io/archive.hpp)

 private:
  void close();  // the per-frame means of this realization

  Options opt_;
  FrameSchedule schedule_;
  double duration_ = 0, lx_ = 0, ly_ = 0;
  std::size_t ny_ = 2, strips_ = 1;
  // This realization.
  std::int64_t realization_ = -1;
  bool pending_ = true;
  std::size_t next_ = 0;
  Spectra mine_;
  // The ensemble: per-realization spectra in index order.
  std::vector<std::int64_t> index_;
  std::vector<Spectra> all_;
};

std::unique_ptr<Observable> make_upstream_noise(const Config& cfg, const ObservableSetup& setup);

}  // namespace hardshock
