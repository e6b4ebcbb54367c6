#include "sim/physics/world_3d.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "sim/asset/vocabulary_3d.h"
#include "sim/physics/pose_math.h"

namespace relnav {

using namespace pose_math;

namespace {

btVector3 bt(const Vec3f& v) { return btVector3(v[0], v[1], v[2]); }
Vec3f vf(const btVector3& v) { return {float(v.x()), float(v.y()), float(v.z())}; }

btMatrix3x3 bt_basis(const Mat3f& r) {
  return btMatrix3x3(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]);
}
Mat3f from_basis(const btMatrix3x3& b) {
  Mat3f r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i * 3 + j] = float(b[i][j]);
  return r;
}

bool is_dynamic(AssetKind k) { return k == AssetKind::kObject; }

}  // namespace

void PhysicsOptions::validate() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("PhysicsOptions: ") + what);
  };
  need(time_step > 0 && time_step <= 0.1f, "time_step must be in (0, 0.1]");
  need(gravity >= 0 && std::isfinite(gravity), "gravity must be >= 0");
  need(solver_iterations >= 1 && solver_iterations <= 1000, "solver_iterations must be in [1, 1000]");
  need(object_friction >= 0 && static_friction >= 0 && rolling_friction >= 0, "friction must be >= 0");
  need(linear_damping >= 0 && linear_damping <= 1 && angular_damping >= 0 && angular_damping <= 1,
       "damping must be in [0, 1]");
  need(object_margin >= 0 && object_margin < 0.05f && static_margin >= 0 && static_margin < 0.05f,
       "margins must be in [0, 0.05)");
  need(contact_distance >= 0, "contact_distance must be >= 0");
}

void SettleOptions::validate() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("SettleOptions: ") + what);
  };
  need(max_linear_speed > 0 && max_angular_speed > 0, "speed thresholds must be positive");
  need(consecutive_steps >= 1, "consecutive_steps must be >= 1");
  need(max_steps >= 0, "max_steps must be >= 0");
}

// ---------------------------------------------------------------------------

struct World3D::Impl {
  std::shared_ptr<const AssetCatalog> catalog;
  WorldSpec spec;
  PhysicsOptions opt;

  // Bullet objects, destroyed in reverse (see ~Impl).
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> rigid;  // index = id - 1

  struct Static {
    const Asset* asset = nullptr;
    int quarter_turns = 0;
    Vec3f com{0, 0, 0};               // dynamic: centre of mass in asset coordinates
    std::vector<Vec3f> vertices;      // dynamic: distinct mesh vertices, for the AABB
  };
  std::vector<Static> statics;  // index = id - 1
  std::vector<BodyInfo> infos;
  std::vector<BodyState> states;
  std::vector<int> dynamic_ids;
  int64_t steps = 0;

  Impl(std::shared_ptr<const AssetCatalog> c, WorldSpec s, PhysicsOptions o)
      : catalog(std::move(c)), spec(std::move(s)), opt(o) {}

  ~Impl() {
    if (world)
      for (auto it = rigid.rbegin(); it != rigid.rend(); ++it) world->removeRigidBody(it->get());
    rigid.clear();
    world.reset();
    solver.reset();
    broadphase.reset();
    dispatcher.reset();
    config.reset();
    shapes.clear();
  }

  btCollisionShape* keep(std::unique_ptr<btCollisionShape> s) {
    shapes.push_back(std::move(s));
    return shapes.back().get();
  }

  btBoxShape* box_shape(const Vec3f& half, float margin) {
    auto b = std::make_unique<btBoxShape>(bt(half));
    // btBoxShape keeps its margin inside the box; it must stay below the half extents.
    const float smallest = std::min({half[0], half[1], half[2]});
    b->setMargin(std::min(margin, 0.4f * smallest));
    btBoxShape* raw = b.get();
    keep(std::move(b));
    return raw;
  }

  // Compound of the asset's boxes, scaled; child positions in body coordinates.
  btCollisionShape* boxes_shape(const Asset& a, const Vec3f& scale) {
    auto compound = std::make_unique<btCompoundShape>(true, static_cast<int>(a.collision.boxes.size()));
    for (const Box3& local : a.collision.boxes) {
      const Box3 b = scaled_box(local, scale);
      const Vec3f c = b.centre(), e = b.size();
      btTransform t;
      t.setIdentity();
      t.setOrigin(bt(c));
      compound->addChildShape(t, box_shape({e[0] / 2, e[1] / 2, e[2] / 2}, opt.static_margin));
    }
    return keep(std::move(compound));
  }

  // Dynamic shape centred on the body's centre of mass `com` (asset coordinates).
  btCollisionShape* object_shape(const Asset& a, Vec3f* com) {
    const Collision& c = a.collision;
    switch (c.type) {
      case CollisionType::kHull: {
        Box3 bb = empty_box();
        for (const Vec3f& p : c.hull_points) grow(&bb, p);
        *com = bb.centre();  // uniform density is not needed; the box centre is close and stable
        auto hull = std::make_unique<btConvexHullShape>();
        for (const Vec3f& p : c.hull_points)
          hull->addPoint(btVector3(p[0] - (*com)[0], p[1] - (*com)[1], p[2] - (*com)[2]), false);
        hull->recalcLocalAabb();
        hull->optimizeConvexHull();  // drops interior points: cheaper support queries
        hull->setMargin(opt.object_margin);
        return keep(std::move(hull));
      }
      case CollisionType::kBox:
        *com = c.centre;
        return box_shape({c.size[0] / 2, c.size[1] / 2, c.size[2] / 2}, opt.object_margin);
      case CollisionType::kCylinder: {
        *com = c.centre;
        auto cyl = std::make_unique<btCylinderShapeZ>(btVector3(c.radius, c.radius, c.height / 2));
        cyl->setMargin(std::min(opt.object_margin, 0.4f * std::min(c.radius, c.height / 2)));
        return keep(std::move(cyl));
      }
      case CollisionType::kSphere: {
        *com = c.centre;
        auto sph = std::make_unique<btSphereShape>(c.radius);
        return keep(std::move(sph));
      }
      case CollisionType::kBoxes: break;
    }
    throw std::invalid_argument("asset '" + a.name + "': objects need hull, box, cylinder or sphere collision");
  }

  void build() {
    opt.validate();
    const Vocabulary& vocab = vocabulary_home();
    // Bullet's default pools (4096 manifolds and algorithms) are zeroed on
    // construction, which cost more than the settling itself; a scene holds a
    // few dozen bodies, and an exhausted pool falls back to the heap.
    btDefaultCollisionConstructionInfo pools;
    pools.m_defaultMaxPersistentManifoldPoolSize = 256;
    pools.m_defaultMaxCollisionAlgorithmPoolSize = 256;
    config = std::make_unique<btDefaultCollisionConfiguration>(pools);
    dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                                      config.get());
    world->setGravity(btVector3(0, 0, -opt.gravity));  // before bodies: addRigidBody copies it
    world->getSolverInfo().m_numIterations = opt.solver_iterations;

    std::map<std::string, int> names;
    for (size_t i = 0; i < spec.bodies.size(); ++i) {
      const BodySpec& bs = spec.bodies[i];
      const int id = static_cast<int>(i) + 1;
      const std::string where = "body " + std::to_string(id) + " ('" + bs.name + "'): ";
      if (id > 65535) throw std::invalid_argument("World3D: more than 65535 bodies");
      if (bs.name.empty()) throw std::invalid_argument(where + "empty name");
      if (!names.emplace(bs.name, id).second) throw std::invalid_argument(where + "duplicate name");
      const Asset* a = catalog->find(bs.asset);
      if (!a) throw std::invalid_argument(where + "unknown asset '" + bs.asset + "'");
      for (float s : bs.scale)
        if (!(s > 0) || !std::isfinite(s)) throw std::invalid_argument(where + "scale must be positive");
      if (a->kind != AssetKind::kStructure && bs.scale != Vec3f{1, 1, 1})
        throw std::invalid_argument(where + "only structures may be scaled");
      for (float p : bs.pose.position)
        if (!std::isfinite(p)) throw std::invalid_argument(where + "position is not finite");

      Static st;
      st.asset = a;
      BodyInfo body_info;
      body_info.id = id;
      body_info.name = bs.name;
      body_info.category = a->name;
      body_info.kind = a->kind;
      body_info.category_id = a->kind == AssetKind::kStructure ? 0 : vocab.id(a->name);
      BodyState state;
      if (body_info.category_id < 0) throw std::invalid_argument(where + "asset '" + a->name + "' has no 3D category");

      btTransform t;
      btCollisionShape* shape = nullptr;
      btScalar mass = 0;
      btVector3 inertia(0, 0, 0);
      if (is_dynamic(a->kind)) {
        if (!(a->mass > 0)) throw std::invalid_argument(where + "object without mass");
        shape = object_shape(*a, &st.com);
        mass = a->mass;
        shape->calculateLocalInertia(mass, inertia);
        btQuaternion q(bs.pose.orientation[0], bs.pose.orientation[1], bs.pose.orientation[2],
                       bs.pose.orientation[3]);
        if (!(q.length2() > 0.25)) throw std::invalid_argument(where + "orientation is not a rotation");
        q.normalize();
        t.setRotation(q);
        t.setOrigin(bt(bs.pose.position) + t.getBasis() * bt(st.com));  // body origin = centre of mass
        std::vector<Vec3f> v;
        for (const MeshPart& part : a->mesh.parts) v.insert(v.end(), part.positions.begin(), part.positions.end());
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end()), v.end());
        st.vertices = std::move(v);
        dynamic_ids.push_back(id);
      } else {
        if (a->collision.type != CollisionType::kBoxes)
          throw std::invalid_argument(where + "static bodies need box collision");
        const auto k = quarter_turns_of(bs.pose.orientation);
        if (!k) throw std::invalid_argument(where + "static bodies may only turn by quarter turns about +z");
        st.quarter_turns = *k;
        shape = boxes_shape(*a, bs.scale);
        t.setIdentity();
        t.setBasis(bt_basis(quarter_rotation(*k)));
        t.setOrigin(bt(bs.pose.position));
        // Regions are fixed: transform them once.
        for (const AssetRegion& r : a->cavities)
          body_info.cavities.push_back({r.name, r.relation, quarter_box(scaled_box(r.box, bs.scale), bs.pose.position, *k)});
        for (const AssetRegion& r : a->supports)
          body_info.supports.push_back({r.name, r.relation, quarter_box(scaled_box(r.box, bs.scale), bs.pose.position, *k)});
        state.pose.position = bs.pose.position;
        state.pose.orientation = quat_from_quarter_turns(*k);
        state.model = model_matrix(quarter_rotation(*k), bs.pose.position, bs.scale);
        state.aabb = quarter_box(scaled_box(a->local_aabb, bs.scale), bs.pose.position, *k);
      }
      btRigidBody::btRigidBodyConstructionInfo ci(mass, nullptr, shape, inertia);
      ci.m_startWorldTransform = t;
      ci.m_friction = is_dynamic(a->kind) ? opt.object_friction : opt.static_friction;
      ci.m_rollingFriction = is_dynamic(a->kind) ? opt.rolling_friction : 0;
      ci.m_spinningFriction = ci.m_rollingFriction;
      ci.m_linearDamping = opt.linear_damping;
      ci.m_angularDamping = opt.angular_damping;
      auto body = std::make_unique<btRigidBody>(ci);
      body->setUserIndex(id);
      // Our own settle criterion decides when things rest; sleeping would
      // freeze bodies by Bullet's coarser thresholds.
      if (is_dynamic(a->kind)) body->setActivationState(DISABLE_DEACTIVATION);
      world->addRigidBody(body.get());
      rigid.push_back(std::move(body));
      statics.push_back(std::move(st));
      infos.push_back(std::move(body_info));
      states.push_back(std::move(state));
    }
    refresh();
  }

  // Copies poses, AABBs and velocities of the dynamic bodies out of Bullet.
  void refresh() {
    for (int id : dynamic_ids) {
      const btRigidBody& b = *rigid[id - 1];
      const Static& st = statics[id - 1];
      BodyState& s = states[id - 1];
      const btTransform& t = b.getWorldTransform();
      const Mat3f r = from_basis(t.getBasis());
      const Vec3f com_w = apply(r, st.com);
      const Vec3f o = vf(t.getOrigin());
      s.pose.position = {o[0] - com_w[0], o[1] - com_w[1], o[2] - com_w[2]};
      const btQuaternion q = t.getRotation();
      s.pose.orientation = {float(q.x()), float(q.y()), float(q.z()), float(q.w())};
      s.model = model_matrix(r, s.pose.position, {1, 1, 1});
      Box3 bb = empty_box();
      for (const Vec3f& v : st.vertices) {
        const Vec3f w = apply(r, v);
        grow(&bb, {w[0] + s.pose.position[0], w[1] + s.pose.position[1], w[2] + s.pose.position[2]});
      }
      s.aabb = bb;
      s.linear_velocity = vf(b.getLinearVelocity());
      s.angular_velocity = vf(b.getAngularVelocity());
    }
  }

  void step_once() {
    world->stepSimulation(opt.time_step, 0, opt.time_step);  // maxSubSteps 0: exactly one step of time_step
    ++steps;
  }

  bool all_slow(const SettleOptions& so) const {
    const double l2 = double(so.max_linear_speed) * so.max_linear_speed;
    const double a2 = double(so.max_angular_speed) * so.max_angular_speed;
    for (int id : dynamic_ids) {
      const btRigidBody& b = *rigid[id - 1];
      if (b.getLinearVelocity().length2() >= l2 || b.getAngularVelocity().length2() >= a2) return false;
    }
    return true;
  }
};

World3D::World3D(std::shared_ptr<const AssetCatalog> catalog, WorldSpec spec, PhysicsOptions options) {
  if (!catalog) throw std::invalid_argument("World3D: no asset catalog");
  impl_ = std::make_unique<Impl>(std::move(catalog), std::move(spec), options);
  impl_->build();
}

World3D::~World3D() = default;
World3D::World3D(World3D&&) noexcept = default;
World3D& World3D::operator=(World3D&&) noexcept = default;

const WorldSpec& World3D::spec() const { return impl_->spec; }
const AssetCatalog& World3D::catalog() const { return *impl_->catalog; }
const PhysicsOptions& World3D::options() const { return impl_->opt; }
int World3D::num_bodies() const { return static_cast<int>(impl_->states.size()); }

namespace {

void check_id(int id, int n) {
  if (id < 1 || id > n)
    throw std::out_of_range("World3D: no body " + std::to_string(id) + " (ids 1.." + std::to_string(n) + ")");
}

}  // namespace

const BodyInfo& World3D::info(int id) const {
  check_id(id, num_bodies());
  return impl_->infos[static_cast<size_t>(id - 1)];
}

const std::vector<BodyInfo>& World3D::infos() const { return impl_->infos; }

const BodyState& World3D::body(int id) const {
  check_id(id, num_bodies());
  return impl_->states[static_cast<size_t>(id - 1)];
}

const std::vector<BodyState>& World3D::bodies() const { return impl_->states; }

int World3D::find(const std::string& name) const {
  for (const BodyInfo& b : impl_->infos)
    if (b.name == name) return b.id;
  return 0;
}

void World3D::step(int n) {
  if (n < 0) throw std::invalid_argument("World3D::step: negative step count");
  for (int i = 0; i < n; ++i) impl_->step_once();
  impl_->refresh();
}

SettleResult World3D::settle(const SettleOptions& options) {
  options.validate();
  SettleResult r;
  int slow = 0;
  while (r.steps < options.max_steps) {
    impl_->step_once();
    ++r.steps;
    slow = impl_->all_slow(options) ? slow + 1 : 0;
    if (slow >= options.consecutive_steps) {
      r.settled = true;
      break;
    }
  }
  impl_->refresh();
  return r;
}

int64_t World3D::steps_taken() const { return impl_->steps; }
double World3D::sim_time() const { return double(impl_->steps) * impl_->opt.time_step; }

std::vector<Contact3> World3D::contacts() const {
  std::vector<Contact3> out;
  btCollisionDispatcher& d = *impl_->dispatcher;
  const int n = d.getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = d.getManifoldByIndexInternal(i);
    const int a = m->getBody0()->getUserIndex(), b = m->getBody1()->getUserIndex();
    for (int j = 0; j < m->getNumContacts(); ++j) {
      const btManifoldPoint& p = m->getContactPoint(j);
      if (p.getDistance() > impl_->opt.contact_distance) continue;
      out.push_back({a, b, vf(p.m_normalWorldOnB)});
    }
  }
  return out;
}

std::vector<Body3> World3D::graph_bodies() const {
  std::vector<Body3> out;
  for (const RoomSpec& r : impl_->spec.rooms) {
    Body3 room;
    room.kind = BodyKind3::kRoom;
    room.category = r.category;
    room.body_id = -1;
    room.box = r.box;
    out.push_back(room);
  }
  for (const BodyInfo& s : impl_->infos) {
    if (s.kind == AssetKind::kStructure) continue;
    Body3 b;
    b.kind = s.kind == AssetKind::kFurniture ? BodyKind3::kFurniture : BodyKind3::kObject;
    b.category = s.category_id;
    b.body_id = s.id;
    b.box = impl_->states[static_cast<size_t>(s.id - 1)].aabb;
    for (const WorldRegion& r : s.supports)
      if (r.relation == EdgeType::kOnTop) b.furniture.top_surfaces.push_back(r.box);
    for (const WorldRegion& r : s.cavities) {
      if (r.relation == EdgeType::kInside) b.furniture.cavities.push_back(r.box);
      if (r.relation == EdgeType::kUnder) b.furniture.under_spaces.push_back(r.box);
    }
    out.push_back(std::move(b));
  }
  return out;
}

void World3D::build_graph(const AgentPose3& agent, SceneGraph* g) const {
  build_graph_3d(graph_bodies(), contacts(), agent, g);
}

std::optional<EdgeType> World3D::relation(int object_id, int furniture_id) const {
  const BodyInfo& o = info(object_id);
  const BodyInfo& f = info(furniture_id);
  if (o.kind != AssetKind::kObject) throw std::invalid_argument("World3D::relation: body " + std::to_string(object_id) + " is not an object");
  if (f.kind != AssetKind::kFurniture)
    throw std::invalid_argument("World3D::relation: body " + std::to_string(furniture_id) + " is not furniture");
  Furniture3 fur;
  for (const WorldRegion& r : f.supports)
    if (r.relation == EdgeType::kOnTop) fur.top_surfaces.push_back(r.box);
  for (const WorldRegion& r : f.cavities) {
    if (r.relation == EdgeType::kInside) fur.cavities.push_back(r.box);
    if (r.relation == EdgeType::kUnder) fur.under_spaces.push_back(r.box);
  }
  const bool rests = contact_from_above(contacts(), object_id, furniture_id);
  return relation_3d(body(object_id).aabb, rests, fur);
}

}  // namespace relnav
