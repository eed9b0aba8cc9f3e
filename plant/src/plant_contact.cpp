// Foot/ground contact: Simbody's contact tracker finds the foot spheres that
// overlap the ground half-space, its compliant contact subsystem applies our
// law (calcFootContactForce) to them; ground anchors give the friction.
#include "plant_impl.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace ironflight::plant {

// The ground half-space, the foot spheres (one clique: they touch only the
// ground) and the contact subsystems with our force generator.
void Plant::Impl::buildContact() {
  spheres.clear();
  const auto& cp = p.contact;
  if (!(cp.sphere_radius > 0.0)) throw std::invalid_argument("plant parameters: contact.sphere_radius must be > 0");
  if (!(cp.stiffness > 0.0) || cp.dissipation < 0.0) {
    throw std::invalid_argument("plant parameters: contact.stiffness must be > 0, dissipation >= 0");
  }
  if (!(cp.dynamic_friction >= 0.0) || !(cp.static_friction >= cp.dynamic_friction)) {
    throw std::invalid_argument("plant parameters: contact friction needs static_friction >= dynamic_friction >= 0");
  }
  if (cp.tangential_stiffness < 0.0 || cp.tangential_damping < 0.0) {
    throw std::invalid_argument("plant parameters: contact.tangential_stiffness/damping must be >= 0");
  }
  tracker = std::make_unique<SimTK::ContactTrackerSubsystem>(*system);
  contact_forces = std::make_unique<SimTK::CompliantContactSubsystem>(*system, *tracker);
  contact_forces->adoptForceGenerator(new FootGroundContact(this));
  // Hertz: k delta^1.5 = 4/3 E sqrt(R) delta^1.5 for a sphere on a rigid plane.
  const SimTK::ContactMaterial sphere_material(3.0 * cp.stiffness / (4.0 * std::sqrt(cp.sphere_radius)), cp.dissipation,
                                               cp.static_friction, cp.dynamic_friction);
  ground_from_surface =
      SimTK::Transform(SimTK::Rotation(0.5 * SimTK::Pi, SimTK::YAxis), SimTK::Vec3(0, 0, cp.ground_height));
  matter->updGround().updBody().addContactSurface(
      ground_from_surface, SimTK::ContactSurface(SimTK::ContactGeometry::HalfSpace(), sphere_material));
  // Spheres touch only the ground.
  const SimTK::ContactCliqueId feet_clique = SimTK::ContactSurface::createNewContactClique();
  for (size_t f = 0; f < cp.feet.size(); ++f) {
    const auto& foot = cp.feet[f];
    if (foot.points.empty()) {
      throw std::invalid_argument("plant parameters: contact.feet[" + std::to_string(f) + "] has no points");
    }
    for (size_t k = 0; k < foot.points.size(); ++k) {
      const auto& pt = foot.points[k];
      const FrameRef fr =
          frameRef(pt.frame, "contact.feet[" + std::to_string(f) + "].points[" + std::to_string(k) + "]");
      ContactSphere sphere;
      sphere.foot = static_cast<int>(f);
      sphere.body = fr.body;
      sphere.station = fr.body_from_frame * toSimTK(pt.offset);
      SimTK::ContactSurface surface(SimTK::ContactGeometry::Sphere(cp.sphere_radius), sphere_material);
      surface.joinClique(feet_clique);
      sphere.which_surface =
          mobods[static_cast<size_t>(fr.body)].updBody().addContactSurface(SimTK::Transform(sphere.station), surface);
      spheres.push_back(sphere);
    }
  }
}

// After realizeTopology: the tracker's index of each contact surface.
void Plant::Impl::indexContactSurfaces() {
  ground_surface = tracker->getContactSurfaceIndex(matter->getGround().getMobilizedBodyIndex(), 0);
  sphere_of_surface.assign(static_cast<size_t>(tracker->getNumSurfaces()), -1);
  for (size_t i = 0; i < spheres.size(); ++i) {
    spheres[i].surface =
        tracker->getContactSurfaceIndex(mobod(spheres[i].body).getMobilizedBodyIndex(), spheres[i].which_surface);
    sphere_of_surface[spheres[i].surface] = static_cast<int>(i);
  }
}

// Force of one foot sphere on the ground half-space, as Simbody's
// HertzCircular generator computes the normal force (Hertz k = 4/3 E sqrt(R)
// with Hunt-Crossley dissipation; the ground is rigid, so the sphere's
// material alone), with the friction of the ground anchor in place of
// Simbody's Stribeck law: a stiff regularised Coulomb law chatters with the
// explicit step and a soft one creeps (docs/plant.md "Ground contact").
// Measured and expressed in the ground surface frame S1, applied to the
// sphere (surface 2).
void Plant::Impl::calcFootContactForce(const SimTK::CircularPointContact& contact, const SimTK::SpatialVec& V_S1S2,
                                       SimTK::ContactForce& out) const {
  using SimTK::Vec3;
  const double x = contact.getDepth();
  if (x <= 0.0) {
    out.clear();
    return;
  }
  if (contact.getSurface1() != ground_surface) {
    throw std::logic_error("plant: foot contact without the ground as its first surface");
  }
  const ContactSphere& sphere = spheres[static_cast<size_t>(sphere_of_surface[contact.getSurface2()])];
  const SimTK::ContactMaterial& material = tracker->getContactSurface(contact.getSurface2()).getMaterial();
  const SimTK::UnitVec3& n = contact.getNormal();
  // The contact origin is half way into the overlap; on a rigid ground the
  // contact point is on the ground surface.
  const Vec3 point = contact.getOrigin() + 0.5 * x * Vec3(n);
  const Vec3 vel = V_S1S2[1] + SimTK::cross(V_S1S2[0], point - contact.getTransform().p());
  const double xdot = -SimTK::dot(vel, n);
  const double f_hertz = (4.0 / 3.0) * material.getStiffness() * std::sqrt(contact.getEffectiveRadius() * x) * x;
  const double fn = f_hertz * (1.0 + 1.5 * material.getDissipation() * xdot);
  if (fn <= 0.0) {  // pulling away faster than the material recovers: no force
    out.setTo(contact.getContactId(), point, SimTK::SpatialVec(Vec3(0.0), Vec3(0.0)), 0.0, 0.0);
    return;
  }
  const Vec3 vel_tangent = vel - SimTK::dot(vel, n) * Vec3(n);
  Vec3 friction = -p.contact.tangential_damping * vel_tangent;
  if (sphere.anchored) {
    const Vec3 stretch = point - ~ground_from_surface * sphere.anchor;
    friction -= p.contact.tangential_stiffness * (stretch - SimTK::dot(stretch, n) * Vec3(n));
  }
  const double magnitude = friction.norm();
  if (magnitude > material.getStaticFriction() * fn) friction *= material.getDynamicFriction() * fn / magnitude;
  const double power = f_hertz * 1.5 * material.getDissipation() * xdot * xdot - SimTK::dot(friction, vel_tangent);
  out.setTo(contact.getContactId(), point, SimTK::SpatialVec(Vec3(0.0), fn * Vec3(n) + friction), 0.4 * f_hertz * x,
            power);
}

// The sphere each contact force of the current state acts on, with the
// force (ground frame); `visit(sphere_index, force)`.
template <class Visit>
void Plant::Impl::forEachFootContact(const SimTK::State& s, Visit visit) const {
  const SimTK::ContactSnapshot& active = tracker->getActiveContacts(s);
  const int count = contact_forces->getNumContactForces(s);
  for (int k = 0; k < count; ++k) {
    const SimTK::ContactForce& f = contact_forces->getContactForce(s, k);
    const SimTK::Contact& c = active.getContactById(f.getContactId());
    visit(static_cast<size_t>(sphere_of_surface[c.getSurface2()]), f);
  }
}

// After each step: new contacts get an anchor, lost contacts drop it, and
// anchors slide when the stiction spring exceeds the static friction.
// Anchors are not Simbody state: when one changes, the contact forces
// cached at this state (a Velocity-stage cache) are recomputed.
void Plant::Impl::updateContactAnchors() {
  const auto& c = p.contact;
  system->realize(state, SimTK::Stage::Velocity);
  std::vector<char> touching(spheres.size(), 0);
  bool changed = false;
  forEachFootContact(state, [&](size_t i, const SimTK::ContactForce& f) {
    const double fn = f.getForceOnSurface2()[1][2];
    if (fn <= 0.0) return;
    touching[i] = 1;
    auto& sphere = spheres[i];
    const SimTK::Vec3& point = f.getContactPoint();
    if (!sphere.anchored) {
      sphere.anchored = true;
      sphere.anchor = point;
      changed = true;
      return;
    }
    const SimTK::Vec3 d = point - sphere.anchor;
    const double stretch = d.norm();
    const SimTK::ContactMaterial& material = tracker->getContactSurface(sphere.surface).getMaterial();
    if (c.tangential_stiffness * stretch > material.getStaticFriction() * fn) {
      sphere.anchor = point - d * (material.getDynamicFriction() * fn / (c.tangential_stiffness * stretch));
      changed = true;
    }
  });
  for (size_t i = 0; i < spheres.size(); ++i) {
    if (spheres[i].anchored && !touching[i]) {
      spheres[i].anchored = false;
      changed = true;
    }
  }
  if (changed) state.invalidateAllCacheAtOrAbove(SimTK::Stage::Velocity);
}

// Per-foot contact wrench (ground on foot, world frame; torque about the
// foot's first contact sphere centre) from the contact forces at `s`.
void Plant::Impl::reportFootContacts(const SimTK::State& s, Interaction& in) const {
  const auto& feet = p.contact.feet;
  in.feet.assign(feet.size(), FootContact{});
  std::vector<SimTK::Vec3> reference(feet.size(), SimTK::Vec3(0.0));
  for (size_t f = 0; f < feet.size(); ++f) in.feet[f].name = feet[f].name;
  for (auto it = spheres.rbegin(); it != spheres.rend(); ++it) {
    reference[static_cast<size_t>(it->foot)] = mobod(it->body).findStationLocationInGround(s, it->station);
  }
  forEachFootContact(s, [&](size_t i, const SimTK::ContactForce& f) {
    const SimTK::SpatialVec& wrench = f.getForceOnSurface2();
    if (wrench[1][2] <= 0.0) return;
    const size_t foot = static_cast<size_t>(spheres[i].foot);
    auto& out = in.feet[foot];
    out.force += toEigen(wrench[1]);
    out.torque += toEigen(wrench[0] + SimTK::cross(f.getContactPoint() - reference[foot], wrench[1]));
    out.active_points += 1;
  });
}

}  // namespace ironflight::plant
