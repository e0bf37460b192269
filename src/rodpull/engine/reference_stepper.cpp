#include "rodpull/engine/reference_stepper.hpp"

#include "rodpull/contact/hertz_history.hpp"
#include "rodpull/geometry/container.hpp"

namespace rodpull {

ReferenceStepper::ReferenceStepper(SimulationConfig config, ParticleStore particles)
    : cfg_(std::move(config)), p_(std::move(particles)), x_ref_(p_.x) {
  shear_side_.assign(p_.size(), Vec3{});
  shear_floor_.assign(p_.size(), Vec3{});
}

Vec3 ReferenceStepper::offset_at(std::uint64_t step) const {
  return base_ + (static_cast<double>(step - origin_) * cfg_.dt) * velocity_;
}

void ReferenceStepper::set_kinematic_velocity(const Vec3& v) {
  base_ = offset_at(step_);
  velocity_ = v;
  origin_ = step_;
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (p_.kinematic[i]) p_.v[i] = v;
}

void ReferenceStepper::place_kinematic() {
  const Vec3 off = offset_at(step_);
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (p_.kinematic[i]) {
      p_.x[i] = x_ref_[i] + off;
      p_.v[i] = velocity_;
    }
}

void ReferenceStepper::setup() {
  place_kinematic();
  evaluate(false);
}

void ReferenceStepper::step() {
  const double half = 0.5 * cfg_.dt;
  ++step_;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.kinematic[i]) continue;
    p_.v[i] += (half / p_.mass[i]) * p_.force[i];
    p_.omega[i] += (half / sphere_inertia(p_.mass[i], p_.radius[i])) * p_.torque[i];
    p_.x[i] += cfg_.dt * p_.v[i];
  }
  place_kinematic();
  evaluate(true);
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.kinematic[i]) continue;
    p_.v[i] += (half / p_.mass[i]) * p_.force[i];
    p_.omega[i] += (half / sphere_inertia(p_.mass[i], p_.radius[i])) * p_.torque[i];
  }
}

void ReferenceStepper::evaluate(bool update) {
  const std::size_t n = p_.size();
  std::vector<Vec3> force(n), torque(n);
  const bool infinite = cfg_.kinematic_mass == KinematicMass::infinite;
  std::map<std::pair<ParticleId, ParticleId>, Vec3> kept;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      if (p_.kinematic[a] && p_.kinematic[b]) continue;
      const bool a_first = p_.id[a] < p_.id[b];
      const std::size_t i = a_first ? a : b, j = a_first ? b : a;
      const Vec3 del = p_.x[i] - p_.x[j];
      const double r = norm(del), radsum = p_.radius[i] + p_.radius[j];
      if (r >= radsum) continue;  // not touching: no force, and the history is dropped
      Vec3 shear{};
      if (const auto it = shear_.find({p_.id[i], p_.id[j]}); it != shear_.end()) shear = it->second;
      const double m_eff =
          effective_mass(p_.mass[i], p_.mass[j], infinite && p_.kinematic[i], infinite && p_.kinematic[j]);
      const ContactForce cf = hertz_history(del, r, radsum - r, p_.radius[i] * p_.radius[j] / radsum, p_.v[i] - p_.v[j],
                                            p_.radius[i] * p_.omega[i] + p_.radius[j] * p_.omega[j], m_eff, shear,
                                            cfg_.contact, cfg_.dt, update);
      kept[{p_.id[i], p_.id[j]}] = shear;
      force[i] += cf.force;
      force[j] -= cf.force;
      torque[i] -= p_.radius[i] * cf.n_cross_ft;
      torque[j] -= p_.radius[j] * cf.n_cross_ft;
    }
  shear_ = std::move(kept);
  const Container& box = cfg_.container;
  const ContainerPose pose = box.pose_at(step_, cfg_.dt);
  kinematic_force_ = {};
  for (std::size_t i = 0; i < n; ++i) {
    if (p_.kinematic[i]) {
      kinematic_force_ += force[i];
    } else {
      if (box.radius > 0.0) {
        const ContactForce cf =
            wall_force(side_contact(p_.x[i], p_.radius[i], box, pose), p_.radius[i], p_.mass[i], p_.v[i], p_.omega[i],
                       shear_side_[i], box.wall, cfg_.dt, update, pose.velocity);
        force[i] += cf.force;
        torque[i] -= p_.radius[i] * cf.n_cross_ft;
      }
      if (box.has_floor) {
        const ContactForce cf =
            wall_force(floor_contact(p_.x[i], p_.radius[i], pose.floor_z), p_.radius[i], p_.mass[i], p_.v[i],
                       p_.omega[i], shear_floor_[i], box.wall, cfg_.dt, update, pose.velocity);
        force[i] += cf.force;
        torque[i] -= p_.radius[i] * cf.n_cross_ft;
      }
      force[i] += p_.mass[i] * cfg_.gravity;
      if (cfg_.drag > 0.0) force[i] -= (cfg_.drag * p_.mass[i]) * p_.v[i];
      if (cfg_.gas.enabled()) force[i] += gas_drag(cfg_.gas, p_.radius[i], p_.v[i]);
    }
    p_.force[i] = force[i];
    p_.torque[i] = torque[i];
  }
}

}  // namespace rodpull
