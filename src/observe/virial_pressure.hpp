#pragma once
// Observable "virial_pressure" (shock and equilibrium): the pressure measured in strips from
// the collisional virial, beside the pressure the equations of state give for the strip's
// density and temperature (issue 15, sec. 4; PHYSICS.md "Equation of state and transport").
//
// Frames at t_k = t_start + k observe.virial_pressure.interval (k = 0 .. F-1, the last at the
// end of the measurement). Strips of width w parallel to the piston: in the shock scenario in
// the piston frame (x from the piston face, as the strip fields), in equilibrium in the lab
// frame. Per strip of area A = w Ly (rho1 = n1, unit mass; p in rho1 u_rms1^2, T in u_rms1^2):
//   kinetic      p_kin  = N T / (n1 A), T the strip's unbiased peculiar temperature (N - 1),
//                at the frame time;
//   collisional  p_coll = sum d |J| / (2 A dt n1) over the impacts whose contact point lies in
//                the strip during the window (t_{k-1}, t_k] (|J| = (1 + e)|g_n|/2 on one disk;
//                frame 0 has no window);
//   measured     p = p_kin + p_coll (the 2D virial: trace of the pressure tensor / 2);
//   EOS          p_Helfand = rho T / (1 - eta)^2 and p_KR = rho T Z_KR(eta) (Kolafa-Rottner,
//                theory/eos.hpp; NaN above its range) at the strip's eta = eta1 rho / rho1;
//   Z = p / (rho T).
// In equilibrium the expectation of p / (n T) is the exact compressibility of the hard-disk
// fluid (Z - 1 = 2 eta g(sigma)), which Z_KR reproduces to its fit accuracy. Behind a shock the
// gas is neither uniform nor in equilibrium: p against p_Helfand is what the Hugoniot points
// computed with the EOS miss.
//
// Per realization (summary keys, ensemble mean and _stderr by the driver):
//   equilibrium: virial_pressure_compressibility, the box's p / (n T) over all windows;
//   shock, at the last frame: virial_pressure_plateau{,_helfand,_eos} averaged over the strips
//   of the plateau (0.4 to 0.8 of the way to the front, as post_shock_density_ratio), the same
//   near the piston (virial_pressure_piston{,_helfand,_eos}: strips 1 and 2, clear of the layer
//   at the face, and their packing fraction virial_pressure_piston_eta), and
//   virial_pressure_piston_mechanical, the force on the piston per unit length over the second half
//   of the run (the engine's piston work / (u_p dt Ly)): the momentum balance the strips must
//   reproduce.
// Ensemble per [frame][strip]: mean and standard error of each field, and the exact sums.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "observe/exact_moments.hpp"
#include "observe/observable.hpp"
#include "observe/sampled_observable.hpp"

namespace hardshock {

/// Raw sums of one frame, per strip: disks and their velocity sums at the frame time, and the
/// collisional virial sum d |J| over the window ending at it; the engine's piston work then.
struct VirialFrameSums {
  std::vector<double> count, sum_vx, sum_vy, sum_v2, virial;
  double piston_work = 0;
  void assign(std::size_t strips);
  template <class Ar>
  void serialize(Ar& ar) {  // checkpoints (io/archive.hpp)
    ar(count, sum_vx, sum_vy, sum_v2, virial, piston_work);
  }
};

/// The fields of one frame per strip (NaN where undefined: no disk, fewer than two disks for
/// T and the pressures, no window at frame 0 for the collisional part).
struct VirialProfile {
  std::vector<double> density, temperature, kinetic, collisional, pressure, helfand, eos,
      compressibility;
};

struct VirialStrips {
  std::size_t strips = 0;
  double width = 0, ly = 0;
  double number_density = 0;    ///< n1 (lambda1^-2)
  double packing_fraction = 0;  ///< eta1
};

/// The profile of a frame; `window` is the time (tau1) its virial sums cover (0: none).
VirialProfile virial_profile(const VirialStrips& g, const VirialFrameSums& s, double window);

class VirialPressure : public ObservableOf<VirialPressure>,
                       public SystemEvent,
                       public CollisionObserver {
 public:
  static constexpr const char* kName = "virial_pressure";
  struct Options {
    double strip;         ///< strip width (lambda1)
    double interval;      ///< tau1 between frames
    bool piston_frame;    ///< strips from the piston face (shock) or the lab origin
    double piston_speed;  ///< u_rms1 (piston frame only)
  };
  VirialPressure(const ObservableSetup& setup, const Options& o);

  SystemEvent* system_event() override { return this; }
  CollisionObserver* collision_observer() override { return this; }
  double next_time() const override;
  void execute(Simulation& sim) override;
  void on_pair(const PairImpact& impact) override;
  void finish(const Simulation& sim) override;
  void scalars(ObservableScalars& out) const override;
  void merge_same(const VirialPressure& o);
  void write(io::h5::Group& group) const override;
  void read(const io::h5::Group& group) override;
  void summarize(nlohmann::json& summary) const override;

  const VirialStrips& strips() const { return strips_; }
  std::size_t frames() const { return schedule_.count; }
  /// This realization's frame k (taken frames only), for tests.
  const VirialFrameSums& frame_sums(std::size_t k) const { return taken_.at(k); }
  VirialProfile profile(std::size_t k) const;
  /// Ensemble fields, in the order the group holds them.
  static const std::vector<std::string>& field_names();
  template <class Ar>
  void serialize(Ar& ar);     // the whole state (io/archive.hpp)
  void check_loaded() const;  ///< every saved frame has the configured strips

 private:
  void take(const Simulation& sim);
  void absorb();
  void add_record(const VirialPressure& src);
  void allocate();

  VirialStrips strips_;
  Options opt_;
  FrameSchedule schedule_;
  double lx_ = 0, diameter_ = 0;
  bool periodic_x_ = false;
  // This realization until it is merged.
  std::int64_t realization_ = -1;
  bool pending_ = true;
  std::size_t next_ = 0;
  double anchor_time_ = 0, anchor_piston_ = 0;  ///< time and piston position of the last frame
  std::vector<double> window_;                  ///< virial sums since the last frame
  std::vector<VirialFrameSums> taken_;
  // The ensemble.
  std::int64_t realizations_ = 0;
  std::vector<ExactMoments> sums_;  // per field, [frame][strip]
};

std::unique_ptr<Observable> make_virial_pressure(const Config& cfg, const ObservableSetup& setup);

}  // namespace hardshock
