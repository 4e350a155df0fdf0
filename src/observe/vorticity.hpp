#pragma once
// Observable "vorticity" (shock scenario): vorticity and baroclinic production on a 2D grid in
// the piston frame, for the Richtmyer-Meshkov-like mechanism of the paper (issue 15, sec. 2).
//
// At frames t = k observe.vorticity.interval after the piston starts, the disks within
// observe.vorticity.depth of the piston face are binned into cells hx x hy (x measured from the
// piston face, as the strip fields; hy tiles Ly exactly). Per cell, from the disks' count and
// velocity sums:
//   rho = n / n1 (rho1 units), u, v the mean lab-frame velocity (u_rms1), T the peculiar
//   temperature (u_rms1^2, the strip fields' unbiased estimator), p = rho T Z(eta1 rho) from
//   the Helfand EOS (theory/eos.hpp; p in rho1 u_rms1^2),
//   omega = dv/dx - du/dy (1/tau1),  B = (drho/dx dp/dy - drho/dy dp/dx) / rho^2 (1/tau1^2),
// by centred differences (periodic in y when the box is; one-sided where a neighbour is
// outside the grid or holds no gas). omega and B are Galilean invariant: the piston frame's
// uniform motion does not enter them. omega_noise is the variance the cell means' sampling
// noise alone gives omega (sum of w^2 T/n over the stencil): the floor omega^2 sits on.
//
// Per realization and frame: the relaxation zone [piston, front] (the front of the grid's
// columns by shock_front) and over it the enstrophy (1/2) int omega^2 dA, its noise floor
// (1/2) int omega_noise dA, and the baroclinic source of enstrophy int omega B dA
// (lambda1^2/tau1^2 and lambda1^2/tau1^3). Ensemble: mean and standard error per cell and frame
// of rho, u, v, p, omega, B, omega^2, B^2 and omega_noise (exact sums, mergeable), and the
// per-realization series. The ensemble mean of omega of a y-homogeneous flow is ~0; the rms
// fields sqrt(<omega^2>), sqrt(<B^2>) carry the signal.
//
// Memory: the ensemble holds 9 x 40 bytes per cell and frame (nx ny frames cells), a
// realization 32 bytes per cell and frame until it is merged: in the headline case (cell 0.5,
// depth 32, 35 x 64 cells, 42 frames at interval 0.2 over 8.2 tau1) 34 MB and 3 MB.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "observe/exact_moments.hpp"
#include "observe/observable.hpp"
#include "observe/sampled_observable.hpp"

namespace hardshock {

/// The grid: nx columns from the piston face, ny rows along y; cell (i, j) at [j nx + i].
struct VorticityGrid {
  std::size_t nx = 0, ny = 0;
  double hx = 0, hy = 0;  ///< cell sides (lambda1)
  bool periodic_y = true;
  std::size_t cells() const { return nx * ny; }
};

/// Raw sums of one frame, per cell: disks and their sums of vx, vy, vx^2 + vy^2 (lab frame).
struct VorticityCellSums {
  std::vector<double> count, sum_vx, sum_vy, sum_v2;
  void assign(std::size_t cells);
  /// Adds a disk at x_from_piston (lambda1 from the piston face), y; outside the grid: ignored.
  void add(const VorticityGrid& g, double x_from_piston, double y, double vx, double vy);
  template <class Ar>
  void serialize(Ar& ar) {  // checkpoints (io/archive.hpp)
    ar(count, sum_vx, sum_vy, sum_v2);
  }
};

/// The fields of one frame, per cell; NaN where undefined (no gas; T, p, B, omega_noise need
/// two disks in the cell).
struct VorticityFrame {
  std::vector<double> density, velocity_x, velocity_y, temperature, pressure, vorticity, baroclinic,
      vorticity_noise;
};

/// The fields of one frame from its sums; n1 (lambda1^-2) and eta1 scale rho and eta.
VorticityFrame vorticity_frame(const VorticityGrid& g, const VorticityCellSums& s,
                               double number_density, double packing_fraction);

/// One frame's integrals over the relaxation zone (cells whose centre lies between the piston
/// face and the front); NaN when no front is found.
struct VorticityZone {
  double front = 0;                  ///< lambda1 from the piston face
  double enstrophy = 0;              ///< (1/2) int omega^2 dA (lambda1^2/tau1^2)
  double enstrophy_noise = 0;        ///< (1/2) int omega_noise dA (lambda1^2/tau1^2)
  double baroclinic_production = 0;  ///< int omega B dA (lambda1^2/tau1^3)
};
VorticityZone vorticity_zone(const VorticityGrid& g, const VorticityCellSums& s,
                             const VorticityFrame& f, double piston_speed, double number_density);

class Vorticity : public ObservableOf<Vorticity>, public SystemEvent {
 public:
  static constexpr const char* kName = "vorticity";
  struct Options {
    double cell;            ///< lambda1
    double interval;        ///< tau1 between frames
    double depth;           ///< lambda1 from the piston face covered by the grid
    double piston_speed;    ///< u_rms1
    double number_density;  ///< n1 (lambda1^-2)
    double packing_fraction;
  };
  Vorticity(const ObservableSetup& setup, const Options& o);

  SystemEvent* system_event() override { return this; }
  double next_time() const override;
  void execute(Simulation& sim) override;
  void scalars(ObservableScalars& out) const override;
  void merge_same(const Vorticity& o);
  void write(io::h5::Group& group) const override;
  void read(const io::h5::Group& group) override;
  void summarize(nlohmann::json& summary) const override;

  const VorticityGrid& grid() const { return grid_; }
  std::size_t frames() const { return schedule_.count; }
  /// The fields of this realization's frame k (taken frames only), for tests.
  VorticityFrame frame(std::size_t k) const;

  /// Per-realization series, one value per frame (NaN where no front or not taken).
  struct Series {
    std::vector<double> front, enstrophy, enstrophy_noise, baroclinic_production;
    template <class Ar>
    void serialize(Ar& ar) {
      ar(front, enstrophy, enstrophy_noise, baroclinic_production);
    }
  };
  /// Ensemble fields, in the order of kFieldNames.
  static const std::vector<std::string>& field_names();
  template <class Ar>
  void serialize(Ar& ar);     // the whole state (io/archive.hpp)
  void check_loaded() const;  ///< every saved frame has the configured grid

 private:
  void absorb();                          // this realization into the ensemble sums
  void add_record(const Vorticity& src);  // src's pending realization
  void add_series(std::int64_t index, const Series& s);
  void check_new(std::int64_t index) const;  // throws if `index` is merged already
  void allocate();
  void write_ensemble(io::h5::Group& group) const;  // no pending realization, sums allocated

  VorticityGrid grid_;
  Options opt_;
  FrameSchedule schedule_;
  // This realization until it is merged (realization_ >= 0 and pending_).
  std::int64_t realization_ = -1;
  bool pending_ = false;
  std::size_t next_ = 0;
  std::vector<VorticityCellSums> taken_;
  Series mine_;
  // The ensemble.
  std::int64_t realizations_ = 0;
  std::vector<ExactMoments> sums_;  // per field, [frame][cell]
  std::vector<std::int64_t> index_;
  std::vector<Series> series_;  // in index order
};

std::unique_ptr<Observable> make_vorticity(const Config& cfg, const ObservableSetup& setup);

}  // namespace hardshock
