#include "s2g/core/mesh.h"

#include <algorithm>
#include <array>
#include <map>
#include <cassert>
#include <cmath>
#include <numeric>

#include "s2g/core/status.h"

namespace s2g::core {
namespace {

// Revolves a closed (r, h) polygon loop about the axis. Vertices with r ~ 0 become single poles.
TriangleMesh RevolveLoop(const std::vector<Eigen::Vector2d>& loop, const Eigen::Vector3d& base,
                         const Eigen::Vector3d& axis_in, int segments) {
  if (segments < 3) throw Error("RevolveLoop: segments " + std::to_string(segments) + " < 3");
  const Eigen::Vector3d axis = axis_in.normalized();
  const Eigen::Vector3d u = AnyOrthogonal(axis), v = axis.cross(u);
  constexpr double kPole = 1e-9;
  std::vector<int> first(loop.size());
  std::vector<Eigen::Vector3d> verts;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const double r = loop[i].x(), h = loop[i].y();
    first[i] = static_cast<int>(verts.size());
    if (r <= kPole) {
      verts.push_back(base + h * axis);
    } else {
      for (int j = 0; j < segments; ++j) {
        const double th = 2.0 * M_PI * j / segments;
        verts.push_back(base + h * axis + r * (std::cos(th) * u + std::sin(th) * v));
      }
    }
  }
  std::vector<Eigen::Vector3i> tris;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const std::size_t k = (i + 1) % loop.size();
    const bool pa = loop[i].x() <= kPole, pb = loop[k].x() <= kPole;
    if (pa && pb) continue;
    for (int j = 0; j < segments; ++j) {
      const int j1 = (j + 1) % segments;
      if (pa) {
        tris.emplace_back(first[i], first[k] + j1, first[k] + j);
      } else if (pb) {
        tris.emplace_back(first[i] + j, first[i] + j1, first[k]);
      } else {
        tris.emplace_back(first[i] + j, first[i] + j1, first[k] + j1);
        tris.emplace_back(first[i] + j, first[k] + j1, first[k] + j);
      }
    }
  }
  TriangleMesh mesh;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(verts.size()));
  for (std::size_t i = 0; i < verts.size(); ++i) mesh.vertices.col(static_cast<Eigen::Index>(i)) = verts[i];
  mesh.faces.resize(3, static_cast<Eigen::Index>(tris.size()));
  for (std::size_t i = 0; i < tris.size(); ++i) mesh.faces.col(static_cast<Eigen::Index>(i)) = tris[i];
  if (mesh.Volume() < 0) mesh.faces.row(1).swap(mesh.faces.row(2));
  return mesh;
}

}  // namespace

TriangleMesh MakeBoxMesh(const Box& box) {
  TriangleMesh m;
  m.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    m.vertices.col(i) = box.center + box.rotation * s.cwiseProduct(box.size);
  }
  m.faces.resize(3, 12);
  // Corner i has x, y, z offsets from bits 0, 1, 2; two outward (CCW) triangles per face.
  const int tri[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                          {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (int f = 0; f < 12; ++f) m.faces.col(f) << tri[f][0], tri[f][1], tri[f][2];
  if (box.rotation.determinant() < 0) m.faces.row(1).swap(m.faces.row(2));
  return m;
}

TriangleMesh MakeCylinderMesh(const Cylinder& c, int segments) {
  const Eigen::Vector3d axis = c.axis.normalized();
  const Eigen::Vector3d base = c.center - 0.5 * c.height * axis;
  return RevolveLoop({{0, 0}, {c.radius, 0}, {c.radius, c.height}, {0, c.height}}, base, axis, segments);
}

TriangleMesh MakeSphereMesh(const Sphere& s, int segments, int rings) {
  std::vector<Eigen::Vector2d> loop;
  for (int i = 0; i <= rings; ++i) {
    const double phi = -M_PI / 2 + M_PI * i / rings;
    loop.emplace_back(i == 0 || i == rings ? 0.0 : s.radius * std::cos(phi), s.radius * std::sin(phi));
  }
  return RevolveLoop(loop, s.center, Eigen::Vector3d::UnitZ(), segments);
}

TriangleMesh MakeRotationalMesh(const Rotational& shape, double thickness, int segments) {
  const auto& p = shape.profile;
  if (p.size() < 2) throw Error("MakeRotationalMesh: profile needs at least 2 points, got " + std::to_string(p.size()));
  std::vector<Eigen::Vector2d> loop;
  if (thickness <= 0.0) {
    if (p.front().x() > 0) loop.emplace_back(0.0, p.front().y());
    loop.insert(loop.end(), p.begin(), p.end());
    if (p.back().x() > 0) loop.emplace_back(0.0, p.back().y());
    return RevolveLoop(loop, shape.base, shape.axis, segments);
  }
  // Thin wall: the profile and its offset by `thickness` to the left of the direction of travel
  // (towards the cavity for a profile that runs outward along the bottom and up the side).
  const std::size_t n = p.size();
  std::vector<Eigen::Vector2d> inner(n);
  auto left = [](const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()).normalized(); };
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector2d nrm = Eigen::Vector2d::Zero();
    if (i > 0) nrm += left(p[i] - p[i - 1]);
    if (i + 1 < n) nrm += left(p[i + 1] - p[i]);
    nrm.normalize();
    double scale = 1.0;
    if (i > 0 && i + 1 < n) scale = 1.0 / std::max(0.3, nrm.dot(left(p[i + 1] - p[i])));  // miter
    inner[i] = p[i] + thickness * scale * nrm;
    if (p[i].x() <= 0.0) inner[i].x() = 0.0;
    inner[i].x() = std::max(0.0, inner[i].x());
  }
  loop.assign(p.begin(), p.end());
  loop.insert(loop.end(), inner.rbegin(), inner.rend());
  return RevolveLoop(loop, shape.base, shape.axis, segments);
}

TriangleMesh MakeTubeMesh(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& radius, int segments) {
  const std::size_t n = path.size();
  if (n < 2) throw Error("MakeTubeMesh: the path needs at least 2 points, got " + std::to_string(n));
  if (radius.size() != 1 && radius.size() != n)
    throw Error("MakeTubeMesh: " + std::to_string(radius.size()) + " radii for " + std::to_string(n) + " path points");
  if (segments < 3) throw Error("MakeTubeMesh: segments " + std::to_string(segments) + " < 3");
  std::vector<Eigen::Vector3d> dir(n - 1);  // unit direction of each segment
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Vector3d d = path[i + 1] - path[i];
    if (!(d.norm() > 1e-9)) throw Error("MakeTubeMesh: path points " + std::to_string(i) + " and " + std::to_string(i + 1) + " coincide");
    dir[i] = d.normalized();
  }
  TriangleMesh mesh;
  const auto ring = static_cast<Eigen::Index>(segments);
  mesh.vertices.resize(3, static_cast<Eigen::Index>(n) * ring + 2);
  // The frame (u, v) is carried along the path by the rotation from one segment's direction to the
  // next (a rotation-minimizing frame); each ring lies in the bisecting plane, widened by 1/cos of
  // half the turn so that the tube keeps its radius through the bend.
  Eigen::Vector3d u = AnyOrthogonal(dir[0]);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = radius.size() == 1 ? radius[0] : radius[i];
    if (!(r > 0)) throw Error("MakeTubeMesh: radius " + std::to_string(i) + " must be positive");
    const Eigen::Vector3d& before = dir[i == 0 ? 0 : i - 1];
    const Eigen::Vector3d& after = dir[i + 1 < n ? i : n - 2];
    if (i > 0 && i + 1 < n) u = Eigen::Quaterniond::FromTwoVectors(dir[i - 1], dir[i]) * u;
    const Eigen::Vector3d t = (before + after).normalized();
    const Eigen::Vector3d uu = (u - u.dot(t) * t).normalized(), vv = t.cross(uu);
    const double widen = 1.0 / std::max(0.3, before.dot(t));  // the miter, as for thin walls
    for (int j = 0; j < segments; ++j) {
      const double th = 2.0 * M_PI * j / segments;
      // Stretched along the bend (uu's component in the turning plane) only: the bisecting plane.
      Eigen::Vector3d radial = std::cos(th) * uu + std::sin(th) * vv;
      const Eigen::Vector3d bend = (after - before).normalized();
      if ((after - before).norm() > 1e-9) radial += (widen - 1.0) * radial.dot(bend) * bend;
      mesh.vertices.col(static_cast<Eigen::Index>(i) * ring + j) = path[i] + r * radial;
    }
  }
  const auto start = static_cast<int>(n) * segments, end = start + 1;
  mesh.vertices.col(start) = path.front();
  mesh.vertices.col(end) = path.back();
  std::vector<Eigen::Vector3i> tris;
  for (std::size_t i = 0; i + 1 < n; ++i)
    for (int j = 0; j < segments; ++j) {
      const int j1 = (j + 1) % segments, a = static_cast<int>(i) * segments, b = a + segments;
      tris.emplace_back(a + j, b + j1, b + j);  // outward: the rings run counter-clockwise about the path
      tris.emplace_back(a + j, a + j1, b + j1);
    }
  for (int j = 0; j < segments; ++j) {
    const int j1 = (j + 1) % segments, last = static_cast<int>(n - 1) * segments;
    tris.emplace_back(start, j1, j);
    tris.emplace_back(end, last + j, last + j1);
  }
  mesh.faces.resize(3, static_cast<Eigen::Index>(tris.size()));
  for (std::size_t i = 0; i < tris.size(); ++i) mesh.faces.col(static_cast<Eigen::Index>(i)) = tris[i];
  return mesh;
}

Eigen::Matrix3Xd SampleSurface(const TriangleMesh& mesh, std::size_t n, Rng& rng, std::vector<int>* faces) {
  if (mesh.empty()) throw Error("SampleSurface: mesh has no faces");
  std::vector<double> cdf(mesh.num_faces());
  double total = 0.0;
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)), b = mesh.vertices.col(mesh.faces(1, f)),
                          c = mesh.vertices.col(mesh.faces(2, f));
    total += 0.5 * (b - a).cross(c - a).norm();
    cdf[static_cast<std::size_t>(f)] = total;
  }
  if (total <= 0.0) throw Error("SampleSurface: mesh has zero area");
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(n));
  if (faces) faces->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = rng.Uniform() * total;
    const auto f = static_cast<Eigen::Index>(std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), r) - cdf.begin()), cdf.size() - 1));
    if (faces) (*faces)[i] = static_cast<int>(f);
    double s = rng.Uniform(), t = rng.Uniform();
    if (s + t > 1.0) { s = 1.0 - s; t = 1.0 - t; }
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)), b = mesh.vertices.col(mesh.faces(1, f)),
                          c = mesh.vertices.col(mesh.faces(2, f));
    out.col(static_cast<Eigen::Index>(i)) = a + s * (b - a) + t * (c - a);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------- AABB
namespace {
struct Node {
  Eigen::AlignedBox3d box;
  int left = -1, right = -1;  // children, or -1 for a leaf
  int begin = 0, end = 0;     // range into the face order, for leaves
};

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Möller–Trumbore; returns t or a negative value.
double RayTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                   const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) < 1e-18) return -1.0;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tv = o - a;
  const double u = tv.dot(pv) * inv;
  if (u < 0.0 || u > 1.0) return -1.0;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0.0 || u + v > 1.0) return -1.0;
  return e2.dot(qv) * inv;
}

bool RayBox(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& o, const Eigen::Vector3d& inv_d, double t0,
            double t1) {
  for (int k = 0; k < 3; ++k) {
    double ta = (box.min()[k] - o[k]) * inv_d[k], tb = (box.max()[k] - o[k]) * inv_d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}
}  // namespace

struct AabbTree::Impl {
  TriangleMesh mesh;
  std::vector<int> order;
  std::vector<Node> nodes;

  Eigen::Vector3d V(int f, int k) const { return mesh.vertices.col(mesh.faces(k, f)); }

  int Build(int begin, int end, const std::vector<Eigen::Vector3d>& centroid) {
    Node node;
    for (int i = begin; i < end; ++i)
      for (int k = 0; k < 3; ++k) node.box.extend(V(order[static_cast<std::size_t>(i)], k));
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(node);
    if (end - begin <= 4) {
      nodes[static_cast<std::size_t>(id)].begin = begin;
      nodes[static_cast<std::size_t>(id)].end = end;
      return id;
    }
    int axis;
    node.box.sizes().maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](int a, int b) {
      return centroid[static_cast<std::size_t>(a)][axis] < centroid[static_cast<std::size_t>(b)][axis];
    });
    const int l = Build(begin, mid, centroid);
    const int r = Build(mid, end, centroid);
    nodes[static_cast<std::size_t>(id)].left = l;
    nodes[static_cast<std::size_t>(id)].right = r;
    return id;
  }

  void Closest(int id, const Eigen::Vector3d& p, Closest& best) const {
    const Node& n = nodes[static_cast<std::size_t>(id)];
    if (n.box.squaredExteriorDistance(p) >= best.distance * best.distance) return;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int f = order[static_cast<std::size_t>(i)];
        const Eigen::Vector3d q = ClosestOnTriangle(p, V(f, 0), V(f, 1), V(f, 2));
        const double d = (q - p).norm();
        if (d < best.distance) best = {q, d, f};
      }
      return;
    }
    const Node& a = nodes[static_cast<std::size_t>(n.left)];
    const Node& b = nodes[static_cast<std::size_t>(n.right)];
    if (a.box.squaredExteriorDistance(p) <= b.box.squaredExteriorDistance(p)) {
      Closest(n.left, p, best);
      Closest(n.right, p, best);
    } else {
      Closest(n.right, p, best);
      Closest(n.left, p, best);
    }
  }

  // Visits every face whose box the ray segment crosses.
  template <class F>
  void Traverse(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t0, double& t1, F&& on_face) const {
    const Eigen::Vector3d inv_d = d.cwiseInverse();
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const Node& n = nodes[static_cast<std::size_t>(stack.back())];
      stack.pop_back();
      if (!RayBox(n.box, o, inv_d, t0, t1)) continue;
      if (n.left < 0) {
        for (int i = n.begin; i < n.end; ++i) on_face(order[static_cast<std::size_t>(i)]);
      } else {
        stack.push_back(n.left);
        stack.push_back(n.right);
      }
    }
  }
};

AabbTree::AabbTree(TriangleMesh mesh) : impl_(std::make_unique<Impl>()) {
  mesh.CheckConsistent();
  if (mesh.empty()) throw Error("AabbTree: mesh has no faces");
  impl_->mesh = std::move(mesh);
  const int nf = static_cast<int>(impl_->mesh.num_faces());
  impl_->order.resize(static_cast<std::size_t>(nf));
  std::iota(impl_->order.begin(), impl_->order.end(), 0);
  std::vector<Eigen::Vector3d> centroid(static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f) centroid[static_cast<std::size_t>(f)] = (impl_->V(f, 0) + impl_->V(f, 1) + impl_->V(f, 2)) / 3.0;
  impl_->nodes.reserve(static_cast<std::size_t>(2 * nf / 4 + 2));
  impl_->Build(0, nf, centroid);
}
AabbTree::~AabbTree() = default;
AabbTree::AabbTree(AabbTree&&) noexcept = default;
AabbTree& AabbTree::operator=(AabbTree&&) noexcept = default;

const TriangleMesh& AabbTree::mesh() const { return impl_->mesh; }

Eigen::Vector3d AabbTree::FaceNormal(int f) const {
  return (impl_->V(f, 1) - impl_->V(f, 0)).cross(impl_->V(f, 2) - impl_->V(f, 0)).normalized();
}

AabbTree::Closest AabbTree::ClosestPoint(const Eigen::Vector3d& p) const {
  Closest best;
  best.distance = std::numeric_limits<double>::infinity();
  impl_->Closest(0, p, best);
  return best;
}

std::optional<AabbTree::Hit> AabbTree::Raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                                               double t_max) const {
  std::optional<Hit> hit;
  double t1 = t_max;
  impl_->Traverse(o, d, t_min, t1, [&](int f) {
    const double t = RayTriangle(o, d, impl_->V(f, 0), impl_->V(f, 1), impl_->V(f, 2));
    if (t > t_min && t <= t1) {
      t1 = t;
      hit = Hit{t, f, o + t * d, FaceNormal(f)};
    }
  });
  return hit;
}

bool AabbTree::Contains(const Eigen::Vector3d& p) const {
  // An irrational-ish direction avoids grazing edges of axis-aligned meshes.
  const Eigen::Vector3d d = Eigen::Vector3d(0.5773, 0.5917, 0.5636).normalized();
  int crossings = 0;
  double t1 = std::numeric_limits<double>::infinity();
  impl_->Traverse(p, d, 0.0, t1, [&](int f) {
    if (RayTriangle(p, d, impl_->V(f, 0), impl_->V(f, 1), impl_->V(f, 2)) > 0.0) ++crossings;
  });
  return crossings % 2 == 1;
}

SurfaceTopology CheckSurfaceTopology(const TriangleMesh& mesh) {
  // Vertex ids by position: the first vertex at each position stands for all of them.
  std::map<std::array<double, 3>, int> first;
  std::vector<int> id(static_cast<std::size_t>(mesh.vertices.cols()));
  for (Eigen::Index v = 0; v < mesh.vertices.cols(); ++v)
    id[static_cast<std::size_t>(v)] =
        first.try_emplace({mesh.vertices(0, v), mesh.vertices(1, v), mesh.vertices(2, v)}, static_cast<int>(v)).first->second;
  std::map<std::pair<int, int>, int> faces_of;  // undirected edge -> its faces
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    const Eigen::Vector3i t = mesh.faces.col(f);
    const int a = id[static_cast<std::size_t>(t[0])], b = id[static_cast<std::size_t>(t[1])], c = id[static_cast<std::size_t>(t[2])];
    if (a == b || b == c || c == a) continue;  // collapsed to a line or point
    for (auto [u, w] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) ++faces_of[{std::min(u, w), std::max(u, w)}];
  }
  SurfaceTopology t;
  for (const auto& [edge, n] : faces_of) {
    if (n == 2) continue;
    (n == 1 ? t.open_edges : t.nonmanifold_edges) += 1;
    if (t.open_edges + t.nonmanifold_edges == 1) {
      t.example_a = mesh.vertices.col(edge.first);
      t.example_b = mesh.vertices.col(edge.second);
    }
  }
  return t;
}

MassProperties ComputeMassProperties(const core::TriangleMesh& mesh) {
  MassProperties mp;
  // Sum over the tetrahedra (0, a, b, c); translate first to a vertex-mean origin for accuracy.
  Eigen::Vector3d origin = mesh.vertices.rowwise().mean();
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // ∫ x xᵀ dV about `origin`
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)) - origin;
    const Eigen::Vector3d b = mesh.vertices.col(mesh.faces(1, f)) - origin;
    const Eigen::Vector3d c = mesh.vertices.col(mesh.faces(2, f)) - origin;
    const double det = a.dot(b.cross(c));
    volume += det / 6.0;
    first += det / 24.0 * (a + b + c);
    const Eigen::Vector3d s = a + b + c;
    second += det / 120.0 * (s * s.transpose() + a * a.transpose() + b * b.transpose() +
                             c * c.transpose());
  }
  if (!(volume > 0))
    throw core::Error("mesh volume is not positive (" + std::to_string(volume) +
                      "): need a closed, outward-oriented mesh");
  const Eigen::Vector3d com_local = first / volume;
  const Eigen::Matrix3d c_com = second - volume * com_local * com_local.transpose();
  mp.volume = volume;
  mp.centroid = origin + com_local;
  mp.inertia_per_density = c_com.trace() * Eigen::Matrix3d::Identity() - c_com;
  mp.max_radius = (mesh.vertices.colwise() - mp.centroid).colwise().norm().maxCoeff();
  return mp;
}

}  // namespace s2g::core
