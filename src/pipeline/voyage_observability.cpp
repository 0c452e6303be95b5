#include "rinskit/pipeline/voyage_observability.hpp"

#include <fmt/format.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "rinskit/aid/aided_navigator.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/scenario.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/documents.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/imu/default_noise.hpp"
#include "rinskit/traj/gnss.hpp"

namespace rinskit::pipeline {

VoyageObservabilityOptions::VoyageObservabilityOptions() {
  noise.gyro_arw = imu::kDefaultAngleRandomWalk;
  noise.accel_vrw = imu::kDefaultVelocityRandomWalk;
}

void VoyageObservabilityOptions::validate() const {
  auto positive = [](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(fmt::format("voyage observability: {} must be > 0 and finite", field));
  };
  positive(duration, "duration");
  positive(rate, "rate");
  positive(gnss_rate, "gnss_rate");
  positive(gnss_position_noise, "gnss_position_noise");
  positive(gnss_velocity_noise, "gnss_velocity_noise");
  positive(attitude_sigma, "attitude_sigma");
  positive(gyro_bias_sigma, "gyro_bias_sigma");
  positive(accel_bias_sigma, "accel_bias_sigma");
  positive(matrix_sigma, "matrix_sigma");
  positive(series_interval, "series_interval");
  if (gnss_rate > rate / 2.0) throw std::invalid_argument("voyage observability: gnss_rate must be at most half the rate");
  if (!(rank_rel_tol > 0.0 && rank_rel_tol < 1.0)) throw std::invalid_argument("voyage observability: rank_rel_tol must be in (0, 1)");
  if (!(correlation_limit > 0.0 && correlation_limit < 1.0))
    throw std::invalid_argument("voyage observability: correlation_limit must be in (0, 1)");
}

namespace {
constexpr int kNav = 9;
constexpr int kStates = 30;
using TomR = Eigen::Matrix<double, kStates, kStates>;

// The R factor of [R; rows] (rows appended to a matrix already in R form).
void absorb(TomR* R, const Eigen::MatrixXd& rows) {
  Eigen::MatrixXd stack(kStates + rows.rows(), kStates);
  stack.topRows(kStates) = *R;
  stack.bottomRows(rows.rows()) = rows;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(stack);
  *R = qr.matrixQR().topRows(kStates).triangularView<Eigen::Upper>();
}
}  // namespace

VoyageObservabilityResult observe_voyage(const VoyageObservabilityOptions& o, const ProgressFn& progress) {
  o.validate();
  const std::shared_ptr<const traj::Trajectory> tr = io::load_trajectory(o.trajectory);
  if (o.duration > tr->duration() + 1e-6)
    throw std::invalid_argument(fmt::format("voyage observability: duration {} s is longer than the trajectory {} ({} s)",
                                            o.duration, tr->spec().name, tr->duration()));
  rotation::Scheme scheme = o.scheme;
  scheme.turntable.heading_isolation = o.heading_isolation;
  const imu::RinsScenario sc(tr, scheme);
  imu::SimulatorOptions so;
  so.dt = 1.0 / o.rate;
  so.noise = false;
  imu::ImuSimulator sim(sc, imu::perfect_imu(), so);
  const imu::TruthState t0 = sc.at(0.0);
  nav::NavState s0;
  s0.q_n_p = m2q(t0.C_n_p);
  s0.v_n = t0.v_n;
  s0.pos = t0.position;

  aid::AidedOptions a;
  a.states.sensor_matrices = true;
  a.noise = o.noise;
  a.initial.attitude = Vec3(o.attitude_sigma, o.attitude_sigma, 10.0 * o.attitude_sigma);
  a.initial.position = o.gnss_position_noise;
  a.initial.velocity = o.gnss_velocity_noise;
  a.initial.gyro_bias = o.gyro_bias_sigma;
  a.initial.accel_bias = o.accel_bias_sigma;
  a.initial.gyro_matrix = o.matrix_sigma;
  a.initial.accel_matrix = o.matrix_sigma;
  a.strapdown.vertical = nav::VerticalChannel::kFree;
  // Without the gravity gradient's δv_U ← (2g/R)·δh: its exponential divergence (×e every
  // 9.5 min) would make Φ(t, 0) span e^50 over 8 h, and no other direction of the total
  // observability matrix could be resolved beside it. Every fix measures the height, so the
  // coupling (3e-6 s⁻²) tells nothing about the sensor states.
  a.vertical_gravity_gradient = false;
  aid::AidedNavigator nav(s0, 0.0, so.dt, t0.C_b_p, a);
  const aid::AidedLayout& L = nav.filter().layout();
  if (L.size() != kStates) throw std::logic_error("voyage observability: the layout is not the calibration's 30 states");

  VoyageObservabilityResult res;
  res.trajectory = tr->spec().name;
  res.duration = o.duration;
  res.states = L.names();
  const Eigen::VectorXd sigma0 = nav.filter().P().diagonal().cwiseSqrt();
  res.sigma0.assign(sigma0.data(), sigma0.data() + kStates);

  // Φ(t, 0) of the error state, its navigation rows advanced at every time update.
  TomR Phi = TomR::Identity();
  std::int64_t seen_predictions = 0;
  auto follow = [&] {
    if (nav.filter().predictions() == seen_predictions) return;
    seen_predictions = nav.filter().predictions();
    const Eigen::Matrix<double, kNav, kStates> M = nav.filter().transition_rows();
    const Eigen::Matrix<double, kNav, kStates> top = M * Phi;
    Phi.topRows<kNav>() = top;
  };
  TomR R = TomR::Zero();
  Eigen::MatrixXd pending(0, kStates);
  const Eigen::DiagonalMatrix<double, kStates> D(sigma0);
  auto series_point = [&](double t) {
    res.t.push_back(t);
    const Eigen::VectorXd s = nav.filter().P().diagonal().cwiseSqrt();
    std::vector<double> row(kStates);
    for (int i = 0; i < kStates; ++i) row[static_cast<std::size_t>(i)] = s(i) / sigma0(i);
    res.sigma_ratio_series.push_back(row);
  };
  series_point(0.0);

  traj::GnssOptions g;
  g.rate = o.gnss_rate;
  g.position_noise = 0.0;
  g.velocity_noise = 0.0;
  g.lever_arm_b = Vec3::Zero();
  traj::GnssSimulator gnss(tr, g);
  const int spu = a.strapdown.samples_per_update;
  const double T = so.dt * spu;
  const std::int64_t n = std::llround(o.duration * o.rate);
  double next_series = o.series_interval;
  imu::ImuSample smp;
  for (std::int64_t k = 1; k <= n; ++k) {
    sim.next(&smp);
    const bool updated = nav.push(smp.dtheta, smp.dv, sim.truth().C_b_p);
    follow();
    if (progress && (k & 0xFFFF) == 0 && !progress(k, n)) throw Cancelled();
    if (!updated) continue;
    const double t = static_cast<double>(k) * so.dt;
    if (t >= gnss.next_time() - 0.5 * T) {
      traj::GnssFix f;
      if (gnss.next(&f)) {
        aid::GnssObservation ob;
        ob.t = f.t;
        ob.position = f.position;
        ob.v_n = f.v_n;
        ob.position_sigma = o.gnss_position_noise;
        ob.velocity_sigma = o.gnss_velocity_noise;
        nav.gnss(ob);
        follow();  // the update's time update came first
        ++res.fixes;
        // The fix's rows of the total observability matrix, whitened, in the scaled states.
        const nav::NavState& s = nav.state();
        const aid::AidedMeasurement mp = aid::gnss_position(L, s.pos.lat, s.pos.h, Vec3::Zero(), Vec3::Zero(), 1.0);
        const aid::AidedMeasurement mv = aid::gnss_velocity(L, Vec3::Zero(), Vec3::Zero(), 1.0);
        Eigen::Matrix<double, 6, kStates> H;
        H.topRows<3>() = mp.H / o.gnss_position_noise;
        H.bottomRows<3>() = mv.H / o.gnss_velocity_noise;
        const Eigen::Matrix<double, 6, kStates> rows = H * Phi * D;
        pending.conservativeResize(pending.rows() + 6, Eigen::NoChange);
        pending.bottomRows<6>() = rows;
        if (pending.rows() >= 60) {
          absorb(&R, pending);
          pending.resize(0, kStates);
        }
      }
    }
    if (t >= next_series - 0.5 * T) {
      series_point(t);
      next_series += o.series_interval;
    }
  }
  if (pending.rows() > 0) absorb(&R, pending);
  if (res.t.back() < o.duration - 0.5 * T) series_point(o.duration);

  // The total observability matrix's singular values and weak directions (O·z = R·z).
  const Eigen::JacobiSVD<TomR> svd(R, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  res.singular_values.assign(sv.data(), sv.data() + kStates);
  for (int i = 0; i < kStates; ++i) {
    if (sv(i) > o.rank_rel_tol * sv(0)) ++res.rank;
    if (sv(i) >= 1.0) ++res.seen;
  }
  for (int i = kStates - 1; i >= 0 && sv(i) < 1.0; --i) {
    WeakDirection w;
    w.singular_value = sv(i);
    const Eigen::VectorXd v = svd.matrixV().col(i);
    for (int k = 0; k < kStates; ++k)
      if (std::abs(v(k)) >= 0.2) w.dominant.emplace_back(res.states[static_cast<std::size_t>(k)], v(k));
    std::sort(w.dominant.begin(), w.dominant.end(),
              [](const auto& x, const auto& y) { return std::abs(x.second) > std::abs(y.second); });
    res.weak.push_back(w);
  }

  // The covariance analysis: final 1σ and the correlations that remain among the sensor states.
  const filter::LayoutMat& P = nav.filter().P();
  const Eigen::VectorXd sf = P.diagonal().cwiseSqrt();
  for (int i = 0; i < kStates; ++i) {
    res.sigma_final.push_back(sf(i));
    res.sigma_ratio.push_back(sf(i) / sigma0(i));
  }
  for (int i = kNav; i < kStates; ++i)
    for (int k = i + 1; k < kStates; ++k) {
      const double rho = P(i, k) / (sf(i) * sf(k));
      if (std::abs(rho) >= o.correlation_limit)
        res.correlated.push_back({res.states[static_cast<std::size_t>(i)], res.states[static_cast<std::size_t>(k)], rho});
    }
  std::sort(res.correlated.begin(), res.correlated.end(),
            [](const auto& x, const auto& y) { return std::abs(x.rho) > std::abs(y.rho); });
  res.information_r = R;
  res.transition = Phi;
  res.covariance = P;
  return res;
}

Json voyage_observability_json(const VoyageObservabilityOptions& o, const VoyageObservabilityResult& r) {
  Json j = document(io::documents::kVoyageObservability);
  j["trajectory"] = r.trajectory;
  j["scheme"] = o.scheme.name;
  j["heading_isolation"] = o.heading_isolation;
  j["duration_s"] = r.duration;
  j["rate_hz"] = o.rate;
  j["gnss"] = {{"rate_hz", o.gnss_rate},
               {"position_noise_m", o.gnss_position_noise},
               {"velocity_noise_mps", o.gnss_velocity_noise},
               {"fixes", r.fixes}};
  // Every state in calibrate's units (navigation: arcsec, m/s, m; the position in radians
  // shown as metres at the start).
  const filter::StateLayout base([] {
    filter::LayoutOptions lo;
    lo.position = true;
    lo.biases = true;
    lo.matrices = true;
    return lo;
  }());
  std::vector<std::string> unit(r.states.size());
  std::vector<double> si(r.states.size(), 1.0);
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const int k = static_cast<int>(i);
    if (k < 3) {
      unit[i] = "arcsec";
      si[i] = units::arcsec;
    } else if (k < 6) {
      unit[i] = "m/s";
    } else if (k < 8) {
      unit[i] = "rad";
    } else if (k == 8) {
      unit[i] = "m";
    } else {
      const calib::StateUnit su = calib::state_unit(base, k);
      unit[i] = su.name;
      si[i] = su.si;
    }
  }
  Json states = Json::object();
  for (std::size_t i = 0; i < r.states.size(); ++i)
    states[r.states[i]] = {{"unit", unit[i]},
                           {"sigma0", r.sigma0[i] / si[i]},
                           {"sigma_final", r.sigma_final[i] / si[i]},
                           {"sigma_ratio", r.sigma_ratio[i]}};
  j["states"] = states;
  j["state_order"] = r.states;
  j["total_observability"] = {{"singular_values", r.singular_values},
                              {"rank", r.rank},
                              {"rank_rel_tol", o.rank_rel_tol},
                              {"seen_beyond_prior", r.seen}};
  Json weak = Json::array();
  for (const WeakDirection& w : r.weak) {
    Json d = Json::object();
    for (const auto& [name, c] : w.dominant) d[name] = c;
    weak.push_back({{"singular_value", w.singular_value}, {"dominant", d}});
  }
  j["total_observability"]["weak_directions"] = weak;
  Json pairs = Json::array();
  for (const auto& p : r.correlated) pairs.push_back({{"a", p.a}, {"b", p.b}, {"rho", p.rho}});
  j["correlated"] = pairs;
  j["correlation_limit"] = o.correlation_limit;
  j["series"] = {{"t_s", r.t}, {"sigma_ratio", r.sigma_ratio_series}};
  return j;
}

}  // namespace rinskit::pipeline
