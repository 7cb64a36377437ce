// SPDX-License-Identifier: MIT
//
// S1–S3 in Bullet 3.24 btSoftBody, set up the way Bullet's own cloth demos do: links from the
// triangle edges, bending constraints of distance 2, default materials and margins, one
// stepSimulation(dt) per frame, `passes` = m_cfg.piterations (Bullet's default is 1).
#include "bullet_scenes.h"

#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>

namespace clothsim::bench {

bool bullet_available() { return true; }

namespace {

btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }

class World : public BulletScene {
 public:
  World() {
    m_dispatcher = std::make_unique<btCollisionDispatcher>(&m_config);
    m_world = std::make_unique<btSoftRigidDynamicsWorld>(m_dispatcher.get(), &m_broadphase, &m_solver, &m_config, nullptr);
    m_world->setGravity(btVector3(0, -9.81f, 0));
    m_info = &m_world->getWorldInfo();
    m_info->m_gravity = btVector3(0, -9.81f, 0);
    m_info->m_dispatcher = m_dispatcher.get();
    m_info->m_broadphase = &m_broadphase;
    m_info->m_sparsesdf.Initialize();
  }
  ~World() override {
    if (m_cloth != nullptr) {
      m_world->removeSoftBody(m_cloth);
      delete m_cloth;
    }
    for (btRigidBody* b : m_bodies) {
      m_world->removeRigidBody(b);
      delete b->getMotionState();
      delete b;
    }
  }

  void positions(std::vector<Vec3>& out) const override {
    out.resize(static_cast<std::size_t>(m_cloth->m_nodes.size()));
    for (int i = 0; i < m_cloth->m_nodes.size(); ++i) {
      const btVector3& x = m_cloth->m_nodes[i].m_x;
      out[static_cast<std::size_t>(i)] = Vec3(x.x(), x.y(), x.z());
    }
  }
  Real penetration() const override { return 0; }

 protected:
  // The cloth from clothsim's own mesh, so that node i is vertex i.
  void make_cloth(const std::vector<Vec3>& x, const std::vector<Triangle>& tris, int passes) {
    std::vector<btScalar> v;
    for (const Vec3& p : x) {
      v.push_back(p.x());
      v.push_back(p.y());
      v.push_back(p.z());
    }
    std::vector<int> t;
    for (const Triangle& tri : tris)
      for (std::uint32_t k : tri.v) t.push_back(static_cast<int>(k));
    m_cloth = btSoftBodyHelpers::CreateFromTriMesh(*m_info, v.data(), t.data(), static_cast<int>(tris.size()), false);
    m_cloth->generateBendingConstraints(2, m_cloth->m_materials[0]);
    m_cloth->m_cfg.piterations = passes;
    m_world->addSoftBody(m_cloth);
  }
  // 1 kg spread evenly over the free nodes; `pinned` nodes get mass 0.
  void set_masses(const std::vector<char>& pinned) {
    int free_nodes = 0;
    for (char p : pinned) free_nodes += p ? 0 : 1;
    for (int i = 0; i < m_cloth->m_nodes.size(); ++i)
      m_cloth->setMass(i, pinned[static_cast<std::size_t>(i)] ? 0 : btScalar(1.0 / free_nodes));
  }
  btRigidBody* add_body(btCollisionShape* shape, const btTransform& at, bool kinematic) {
    auto* motion = new btDefaultMotionState(at);
    btRigidBody::btRigidBodyConstructionInfo info(0, motion, shape);
    auto* body = new btRigidBody(info);
    if (kinematic) {
      body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
      body->setActivationState(DISABLE_DEACTIVATION);
    }
    m_world->addRigidBody(body);
    m_bodies.push_back(body);
    return body;
  }

  btSoftBodyRigidBodyCollisionConfiguration m_config;
  std::unique_ptr<btCollisionDispatcher> m_dispatcher;
  btDbvtBroadphase m_broadphase;
  btSequentialImpulseConstraintSolver m_solver;
  std::unique_ptr<btSoftRigidDynamicsWorld> m_world;
  btSoftBodyWorldInfo* m_info = nullptr;
  btSoftBody* m_cloth = nullptr;
  std::vector<btRigidBody*> m_bodies;
};

class Flag : public World {
 public:
  Flag(int passes, const std::vector<Vec3>& x, const std::vector<Triangle>& tris) {
    make_cloth(x, tris, passes);
    std::vector<char> pinned(x.size(), 0);
    for (std::size_t i = 0; i < x.size(); ++i) pinned[i] = x[i].y() >= Real(1) - Real(1e-6) ? 1 : 0;  // row 0 at y = 1
    set_masses(pinned);
  }
  void step(double, double dt) override { m_world->stepSimulation(btScalar(dt), 0); }
};

class Drape : public World {
 public:
  Drape(int passes, const std::vector<Vec3>& x, const std::vector<Triangle>& tris) : m_sphere(0.3f) {
    make_cloth(x, tris, passes);
    set_masses(std::vector<char>(x.size(), 0));
    btTransform at;
    at.setIdentity();
    add_body(&m_sphere, at, false);
  }
  void step(double, double dt) override { m_world->stepSimulation(btScalar(dt), 0); }
  Real penetration() const override {
    Real worst = 0;
    for (int i = 0; i < m_cloth->m_nodes.size(); ++i) worst = std::max(worst, Real(0.3f - m_cloth->m_nodes[i].m_x.length()));
    return worst;
  }

 private:
  btSphereShape m_sphere;
};

class Legs : public World {
 public:
  Legs(int passes, const std::vector<Vec3>& x, const std::vector<Triangle>& tris) : m_leg(0.08f, 0.4f), m_rest(x) {
    make_cloth(x, tris, passes);
    std::vector<char> pinned(x.size(), 0);
    for (std::size_t i = 0; i < x.size(); ++i) pinned[i] = x[i].y() >= Real(1) - Real(1e-6) ? 1 : 0;  // top ring
    set_masses(pinned);
    m_pinned = pinned;
    btTransform at;
    at.setIdentity();
    m_legs[0] = add_body(&m_leg, at, true);
    m_legs[1] = add_body(&m_leg, at, true);
    place(0);
  }
  void step(double t, double dt) override {
    place(t);
    // Pinned nodes ride with the hip (mass 0 nodes are moved by hand).
    for (int i = 0; i < m_cloth->m_nodes.size(); ++i) {
      if (!m_pinned[static_cast<std::size_t>(i)]) continue;
      btSoftBody::Node& n = m_cloth->m_nodes[i];
      const btVector3 target = bt(m_rest[static_cast<std::size_t>(i)]) + btVector3(btScalar(t), 0, 0);
      n.m_v = (target - n.m_x) / btScalar(dt);
      n.m_x = target;
      n.m_q = target;
    }
    m_world->stepSimulation(btScalar(dt), 0);
  }
  Real penetration() const override {
    Real worst = 0;
    for (int i = 0; i < m_cloth->m_nodes.size(); ++i) {
      const btVector3& p = m_cloth->m_nodes[i].m_x;
      for (const btVector3* ends : {m_ends[0], m_ends[1]}) {
        const btVector3 ab = ends[1] - ends[0];
        const btScalar s = std::clamp((p - ends[0]).dot(ab) / ab.length2(), btScalar(0), btScalar(1));
        worst = std::max(worst, Real(0.08f - (p - (ends[0] + s * ab)).length()));
      }
    }
    return worst;
  }

 private:
  // θ_L = +30°·sin(2π t), θ_R = −θ_L about z, pivots at the hip ± 0.1 m on z; capsules hang 0.4 m.
  void place(double t) {
    const btScalar theta = btScalar(30.0 * M_PI / 180.0 * std::sin(2 * M_PI * t));
    for (int side = 0; side < 2; ++side) {
      const btScalar a = side == 0 ? theta : -theta;
      const btVector3 pivot(btScalar(t), 1.0f, side == 0 ? 0.1f : -0.1f);
      const btQuaternion q(btVector3(0, 0, 1), a);
      const btVector3 down = quatRotate(q, btVector3(0, -1, 0));
      btTransform at(q, pivot + 0.2f * down);
      m_legs[side]->getMotionState()->setWorldTransform(at);
      m_legs[side]->setWorldTransform(at);
      m_ends[side][0] = pivot;
      m_ends[side][1] = pivot + 0.4f * down;
    }
  }
  btCapsuleShape m_leg;
  std::vector<Vec3> m_rest;
  std::vector<char> m_pinned;
  btRigidBody* m_legs[2] = {nullptr, nullptr};
  btVector3 m_ends[2][2];
};

}  // namespace

std::unique_ptr<BulletScene> make_bullet_scene(const std::string& scene, int passes, const std::vector<Vec3>& x,
                                               const std::vector<Triangle>& tris) {
  if (scene.rfind("s1-flag", 0) == 0) return std::make_unique<Flag>(passes, x, tris);
  if (scene == "s2-drape") return std::make_unique<Drape>(passes, x, tris);
  if (scene == "s3-legs") return std::make_unique<Legs>(passes, x, tris);
  return nullptr;
}

}  // namespace clothsim::bench
