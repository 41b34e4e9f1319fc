#include "control/iterate/drive_iterator.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "config/diagnostic.hpp"
#include "control/iterate/state_file.hpp"

namespace shake::control::iterate {

namespace {

Spectra forward(RealFft& fft, const TimeSignals& x) {
  Spectra X;
  fft.forward(x, X);
  return X;
}

void require_signal(const TimeSignals& x, Eigen::Index samples, Eigen::Index channels,
                    const char* what) {
  if (x.rows() != samples || x.cols() != channels) {
    throw std::invalid_argument(std::string("drive iterator: ") + what + " is " +
                                std::to_string(x.rows()) + " x " + std::to_string(x.cols()) +
                                ", expected " + std::to_string(samples) + " samples x " +
                                std::to_string(channels) + " channels");
  }
  if (!x.allFinite()) {
    throw std::invalid_argument(std::string("drive iterator: ") + what +
                                " contains NaN or infinite samples");
  }
}

}  // namespace

DriveIterator::DriveIterator(const config::RigConfig& rig, const TimeSignals& reference,
                             const LineMatrices& j0, const Spectra& noise_floor)
    : fft_(reference.rows(), reference.cols()),
      limits_(rig),
      settings_(rig.iteration),
      core_((require_signal(reference, reference.rows(),
                            static_cast<Eigen::Index>(rig.channels.size()), "reference"),
             forward(fft_, reference)),
            j0, rig.iteration, noise_floor,
            rig.fs_hz / static_cast<double>(std::max<Eigen::Index>(reference.rows(), 1))) {}

const RunPlan& DriveIterator::next_run() {
  if (plan_) return *plan_;
  RunPlan plan;
  plan.kind = core_.next_kind();
  plan.iteration = core_.iteration();
  fft_.inverse(core_.planned_drive(), plan.drive);
  // At rest at both ends: the fade from hold into the drive and back then moves nothing.
  const Eigen::Index last = plan.drive.rows() - 1;
  plan.rest_offset_m = Eigen::VectorXd::Zero(plan.drive.cols());
  if (last > 0) {
    plan.rest_offset_m = 0.5 * (plan.drive.row(0) + plan.drive.row(last)).transpose();
    plan.drive.rowwise() -= plan.rest_offset_m.transpose();
  }
  plan.limits = limits_.check(plan.drive);
  if (!plan.limits.ok()) {
    if (settings_.scale_to_limits) {
      plan.scale = plan.limits.fit_scale * (1.0 - 1e-9);  // strictly inside after round-off
      plan.drive *= plan.scale;
    } else {
      plan.refused = true;
      plan.refusal = std::string(run_kind_name(plan.kind)) + " run " +
                     std::to_string(plan.iteration) + " refused: " + plan.limits.describe() +
                     "; a scale of " + std::to_string(plan.limits.fit_scale) + " would fit";
    }
  }
  plan_ = std::move(plan);
  return *plan_;
}

void DriveIterator::record_response(const TimeSignals& response) {
  if (!plan_) throw std::logic_error("drive iterator: no run was planned (call next_run first)");
  if (plan_->refused) throw std::logic_error("drive iterator: " + plan_->refusal);
  require_signal(response, fft_.samples(), fft_.channels(), "response");
  fft_.forward(response, scratch_);
  core_.record_response(scratch_, plan_->scale);
  plan_.reset();
}

void DriveIterator::set_scale_to_limits(bool scale) {
  settings_.scale_to_limits = scale;
  plan_.reset();
}

void DriveIterator::save_state(const std::string& path, const FileSeal* seal) const {
  iterate::save_state(core_.state(), path, StateEncoding::Hdf5, seal);
}

void DriveIterator::load_state(const std::string& path, const FileSeal* seal) {
  IterationState st = iterate::load_state(path, seal);
  const auto fail = [&](const std::string& key, const std::string& message) {
    throw config::InputError(config::Diagnostic{path, 0, 0, key, message});
  };
  const Spectra& r = core_.reference();
  if (st.channels() != r.rows() || st.lines() != r.cols()) {
    fail("reference", "saved for " + std::to_string(st.channels()) + " channels x " +
                          std::to_string(st.lines()) + " lines, this campaign has " +
                          std::to_string(r.rows()) + " x " + std::to_string(r.cols()));
  }
  if ((st.reference - r).norm() > 1e-9 * r.norm()) {
    fail("reference", "saved for a different reference signal");
  }
  if (st.method != settings_.method) {
    fail("method", "saved by the other iteration method");
  }
  try {
    SpectralIteration resumed(std::move(st), settings_);
    core_ = std::move(resumed);
  } catch (const std::invalid_argument& e) {
    fail("", e.what());
  }
  plan_.reset();
}

}  // namespace shake::control::iterate
