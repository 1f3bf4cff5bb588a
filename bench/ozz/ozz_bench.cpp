// ozz_bench: ozz-animation 0.16's runtime jobs timed on data shaped like the rows of
// `qbatch-bench --suite skinning` (bench/suite_skinning.c), one thread, CSV on stdout:
//
//   row,backend,unit,median,min
//
// row: qbatch-bench's row name where the shape is the same (see bench/ozz/README.md for what
// differs inside a row), backend: ozz, unit: ns/joint, ns/joint-instance (the crowd) or
// ns/vertex as qbatch-bench names them, median and min over
// --repeat samples of --sample-time seconds of calls each. Notes on the data go to stderr.
//
// Not part of qbatch's build: bench/ozz/run.sh builds it against an ozz checkout.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <regex>
#include <string>
#include <vector>

#include "ozz/animation/offline/animation_builder.h"
#include "ozz/animation/offline/raw_animation.h"
#include "ozz/animation/offline/raw_skeleton.h"
#include "ozz/animation/offline/skeleton_builder.h"
#include "ozz/animation/runtime/animation.h"
#include "ozz/animation/runtime/blending_job.h"
#include "ozz/animation/runtime/local_to_model_job.h"
#include "ozz/animation/runtime/sampling_job.h"
#include "ozz/animation/runtime/skeleton.h"
#include "ozz/base/maths/simd_math.h"
#include "ozz/base/maths/soa_transform.h"
#include "ozz/base/span.h"
#include "ozz/geometry/runtime/skinning_job.h"

namespace {

namespace oa = ozz::animation;
namespace om = ozz::math;

// ---- qbatch-bench's generator and its order of draws (bench/suite_skinning.c) ----

uint64_t rng_state = 88172645463325252ull;

double uni() {
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return static_cast<double>(rng_state >> 11) / 9007199254740992.0;
}

void rquat(float* q) {
  double v[4], n = 0;
  for (int k = 0; k < 4; k++) v[k] = uni() * 2 - 1, n += v[k] * v[k];
  for (int k = 0; k < 4; k++) q[k] = static_cast<float>(v[k] / std::sqrt(n));
}

constexpr int KEYS = 30;    // keys a track, over 1 s
constexpr int MAXJ = 128;   // tracks, joints
constexpr size_t NV = 100000;  // vertices
constexpr size_t PJ = 128;     // palette joints

struct Data {
  float times[KEYS];
  float rot[MAXJ][4 * KEYS], tr[MAXJ][3 * KEYS], sc[MAXJ][KEYS];
  float seeks[1024];
  int16_t par[MAXJ];
  // skinning streams as qbatch makes them: indices 4 a vertex (8 bytes), weights 4 a vertex
  // (16 bytes); positions and normals as float3 arrays (12-byte stride) for ozz
  std::vector<uint16_t> jx;
  std::vector<float> wt, pos, nrm, opos, onrm;
  // model and bind poses of the palette
  float model_q[PJ][4], model_t[PJ][3], bind_q[PJ][4], bind_t[PJ][3];
};

// qbatch's interleaved vertex (48 bytes), the AoS rows' layout
struct Vertex {
  float pos[3], nrm[3];
  uint16_t j[4];
  float w[4];
};
static_assert(sizeof(Vertex) == 48, "qbatch's AoS vertex is 48 bytes");

// The draws in suite_skinning.c's order: clip keys, seeks, parents, vertices, the palette's
// model and bind poses. Everything after that (blend layers, l2m inputs) is random in the same
// way (unit quaternions, translations in [0, 1), scale 1) but not the same numbers.
void make_data(Data& d) {
  for (int k = 0; k < KEYS; k++) d.times[k] = static_cast<float>(k) / (KEYS - 1);
  for (int j = 0; j < MAXJ; j++)
    for (int k = 0; k < KEYS; k++) {
      rquat(&d.rot[j][4 * k]);
      for (int e = 0; e < 3; e++) d.tr[j][3 * k + e] = static_cast<float>(uni());
      d.sc[j][k] = 1.0f + 0.1f * static_cast<float>(uni());
    }
  for (int i = 0; i < 1024; i++) d.seeks[i] = static_cast<float>(uni());
  for (int j = 0; j < MAXJ; j++)
    d.par[j] = j == 0 ? -1 : (j % 5 ? static_cast<int16_t>(j - 1) : static_cast<int16_t>(uni() * j));
  d.jx.resize(4 * NV), d.wt.resize(4 * NV);
  d.pos.resize(3 * NV), d.nrm.resize(3 * NV), d.opos.resize(3 * NV), d.onrm.resize(3 * NV);
  for (size_t v = 0; v < NV; v++) {
    for (int c = 0; c < 3; c++) d.pos[3 * v + c] = static_cast<float>(uni());
    d.nrm[3 * v + 0] = 0.6f, d.nrm[3 * v + 1] = 0.8f, d.nrm[3 * v + 2] = 0.0f;
    const size_t base = static_cast<size_t>(uni() * (PJ - 4));
    double w[4], s = 0;
    for (int k = 0; k < 4; k++) w[k] = uni() + 0.01, s += w[k];
    for (int k = 0; k < 4; k++)
      d.jx[4 * v + k] = static_cast<uint16_t>(base + k), d.wt[4 * v + k] = static_cast<float>(w[k] / s);
  }
  for (int p = 0; p < 2; p++)
    for (size_t j = 0; j < PJ; j++) {
      rquat(p ? d.bind_q[j] : d.model_q[j]);
      for (int e = 0; e < 3; e++) (p ? d.bind_t[j] : d.model_t[j])[e] = static_cast<float>(uni());
    }
}

// J joints of random local transforms (qbatch's pose(): unit quaternion, translation in
// [0, 1), scale 1), as ozz's SoA blocks of 4 joints
std::vector<om::SoaTransform> random_pose(int J) {
  std::vector<om::SoaTransform> p(static_cast<size_t>((J + 3) / 4));
  for (int b = 0; b < (J + 3) / 4; b++) {
    float q[4][4], t[4][3];
    for (int l = 0; l < 4; l++) {
      rquat(q[l]);
      for (int e = 0; e < 3; e++) t[l][e] = static_cast<float>(uni());
    }
    om::SoaTransform& s = p[b];
    s.rotation.x = om::simd_float4::Load(q[0][0], q[1][0], q[2][0], q[3][0]);
    s.rotation.y = om::simd_float4::Load(q[0][1], q[1][1], q[2][1], q[3][1]);
    s.rotation.z = om::simd_float4::Load(q[0][2], q[1][2], q[2][2], q[3][2]);
    s.rotation.w = om::simd_float4::Load(q[0][3], q[1][3], q[2][3], q[3][3]);
    s.translation.x = om::simd_float4::Load(t[0][0], t[1][0], t[2][0], t[3][0]);
    s.translation.y = om::simd_float4::Load(t[0][1], t[1][1], t[2][1], t[3][1]);
    s.translation.z = om::simd_float4::Load(t[0][2], t[1][2], t[2][2], t[3][2]);
    s.scale.x = s.scale.y = s.scale.z = om::simd_float4::one();
  }
  return p;
}

// ---- timing ----

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Options {
  int repeat = 15;
  double sample_time = 0.01;  // seconds of calls a sample
  bool has_re = false;
  std::regex re;
};

struct Result {
  double med, mn;
};

// One warm call, five timed calls whose median sets the calls a sample (at least one, enough
// for sample_time), then `repeat` samples; ns per unit: median and minimum.
Result timeit(const Options& o, const std::function<void()>& f, double units) {
  f();
  double w[5];
  for (double& x : w) {
    const double t0 = now();
    f();
    x = now() - t0;
  }
  std::sort(w, w + 5);
  const double calls = o.sample_time / std::max(w[2], 1e-9);
  const long inner = calls < 1 ? 1 : calls > 1e9 ? 1000000000L : static_cast<long>(std::ceil(calls));
  std::vector<double> s(static_cast<size_t>(o.repeat));
  for (double& x : s) {
    const double t0 = now();
    for (long i = 0; i < inner; i++) f();
    x = (now() - t0) / static_cast<double>(inner) / units * 1e9;
  }
  std::sort(s.begin(), s.end());
  return {s[s.size() / 2], s[0]};
}

// RFC 4180: quote a field holding a comma, a quote or a line break, doubling its quotes
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

struct Row {
  std::string name, unit;
  std::function<void(const Options&)> run;  // times the row and prints its line
};

bool wanted(const Options& o, const std::string& name) {
  if (!o.has_re) return true;
  return std::regex_search(name, o.re) || std::regex_search(name + "/ozz", o.re);
}

void emit(const std::string& row, const char* unit, Result r) {
  std::printf("%s,ozz,%s,%.4f,%.4f\n", csv_field(row).c_str(), unit, r.med, r.mn);
  std::fflush(stdout);
}

void fail(const char* what) {
  std::fprintf(stderr, "ozz_bench: %s\n", what);
  std::exit(3);
}

// ---- sampling ----

ozz::unique_ptr<oa::Animation> build_animation(const Data& d, int J) {
  oa::offline::RawAnimation raw;
  raw.duration = 1.0f;
  raw.tracks.resize(static_cast<size_t>(J));
  for (int j = 0; j < J; j++) {
    auto& t = raw.tracks[static_cast<size_t>(j)];
    for (int k = 0; k < KEYS; k++) {
      const float* q = &d.rot[j][4 * k];
      const float* p = &d.tr[j][3 * k];
      const float s = d.sc[j][k];
      t.translations.push_back({d.times[k], om::Float3(p[0], p[1], p[2])});
      t.rotations.push_back({d.times[k], om::Quaternion(q[0], q[1], q[2], q[3])});
      t.scales.push_back({d.times[k], om::Float3(s, s, s)});
    }
  }
  if (!raw.Validate()) fail("RawAnimation::Validate failed");
  oa::offline::AnimationBuilder builder;  // no optimiser, no iframes (the defaults)
  auto anim = builder(raw);
  if (!anim) fail("AnimationBuilder failed");
  return anim;
}

// ---- local to model ----

// The RawSkeleton of qbatch's parent array (first J joints): joint j named "j<j>", children in
// index order. ozz's SkeletonBuilder numbers joints depth-first; `order` gets the qbatch index of
// each ozz joint. Returns the skeleton, checking that the hierarchy is the same.
ozz::unique_ptr<oa::Skeleton> build_skeleton(const int16_t* par, int J, std::vector<int>& order) {
  std::vector<std::vector<int>> kids(static_cast<size_t>(J));
  std::vector<int> roots;
  for (int j = 0; j < J; j++) (par[j] < 0 ? roots : kids[static_cast<size_t>(par[j])]).push_back(j);
  std::function<void(oa::offline::RawSkeleton::Joint&, int)> fill = [&](oa::offline::RawSkeleton::Joint& n, int j) {
    n.name = ("j" + std::to_string(j)).c_str();
    n.transform = om::Transform::identity();
    n.children.resize(kids[static_cast<size_t>(j)].size());
    for (size_t c = 0; c < n.children.size(); c++) fill(n.children[c], kids[static_cast<size_t>(j)][c]);
  };
  oa::offline::RawSkeleton raw;
  raw.roots.resize(roots.size());
  for (size_t r = 0; r < roots.size(); r++) fill(raw.roots[r], roots[r]);
  if (!raw.Validate()) fail("RawSkeleton::Validate failed");
  oa::offline::SkeletonBuilder builder;
  auto sk = builder(raw);
  if (!sk || sk->num_joints() != J) fail("SkeletonBuilder failed");
  order.assign(static_cast<size_t>(J), -1);
  for (int i = 0; i < J; i++) order[static_cast<size_t>(i)] = std::atoi(sk->joint_names()[i] + 1);
  for (int i = 0; i < J; i++) {  // same tree: the parent of ozz's joint i is qbatch's parent of it
    const int p = sk->joint_parents()[i];
    const int qp = par[order[static_cast<size_t>(i)]];
    if ((p < 0) != (qp < 0) || (p >= 0 && order[static_cast<size_t>(p)] != qp)) fail("skeleton hierarchy differs");
  }
  return sk;
}

const char* usage_text =
    "usage: ozz_bench [--repeat N] [--sample-time S] [--rows REGEX] [--list] [--help]\n"
    "Times ozz-animation's SamplingJob, LocalToModelJob, BlendingJob and SkinningJob on data\n"
    "shaped like qbatch-bench --suite skinning's rows, one thread; CSV on stdout:\n"
    "row,backend,unit,median,min (ns per joint, per joint and instance, or per vertex).\n"
    "  --repeat N        samples a row (default 15); median and min over them\n"
    "  --sample-time S   seconds of calls a sample (default 0.01); the calls a sample come\n"
    "                    from the median of 5 warm calls\n"
    "  --rows REGEX      POSIX extended regex over row names (or ROW/ozz); default every row\n"
    "  --list            print the row names (those --rows selects), one a line, and exit\n";

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "ozz_bench: %s\n%s", msg.c_str(), usage_text);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  bool list = false;
  for (int i = 1; i < argc; i++) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::fputs(usage_text, stdout);
      return 0;
    } else if (a == "--list") {
      list = true;
    } else if (a == "--repeat") {
      if (!value(v)) return usage_error("--repeat needs a value");
      char* e;
      const long n = std::strtol(v.c_str(), &e, 10);
      if (*e || n < 1 || n > 100000) return usage_error("bad --repeat '" + v + "' (1 to 100000)");
      o.repeat = static_cast<int>(n);
    } else if (a == "--sample-time") {
      if (!value(v)) return usage_error("--sample-time needs a value");
      char* e;
      const double s = std::strtod(v.c_str(), &e);
      if (*e || !(s > 0) || s > 60) return usage_error("bad --sample-time '" + v + "' (seconds, > 0, <= 60)");
      o.sample_time = s;
    } else if (a == "--rows") {
      if (!value(v)) return usage_error("--rows needs a value");
      try {
        o.re = std::regex(v, std::regex::extended | std::regex::nosubs);
      } catch (const std::regex_error& e) {
        return usage_error("bad --rows regex '" + v + "': " + e.what());
      }
      o.has_re = true;
    } else {
      return usage_error("unknown argument '" + a + "'");
    }
  }

  static Data d;  // about 90 KB of keys; the vertex streams are vectors
  make_data(d);

  std::vector<Row> rows;

  // Sampling: qbatch's clips (J tracks of 30 keys over 1 s: rotation, translation and uniform
  // scale keys, the scale as ozz's float3), playback advancing 1/60 s a call and wrapping as
  // qbatch's row does, random seeks cycling through the same 1024 random times.
  for (int playback = 1; playback >= 0; playback--)
    for (int J : {64, 128}) {
      const std::string name = std::string(playback ? "sample playback 60 Hz, " : "sample random seeks, ") +
                               std::to_string(J) + " joints (nlerp)";
      rows.push_back({name, "ns/joint", [&, J, playback, name](const Options& op) {
                        auto anim = build_animation(d, J);
                        oa::SamplingJob::Context ctx(J);
                        std::vector<om::SoaTransform> out(static_cast<size_t>(J / 4));
                        float t = 0.0f;
                        int seek = 0;
                        oa::SamplingJob job;
                        job.animation = anim.get();
                        job.context = &ctx;
                        job.output = ozz::make_span(out);
                        if (!job.Validate()) fail("SamplingJob::Validate failed");
                        auto call = [&] {
                          if (playback) {
                            job.ratio = t;  // the clip lasts 1 s: ratio = time
                            t += 1.0f / 60.0f;
                            if (t > 1.0f) t -= 1.0f;
                          } else {
                            job.ratio = d.seeks[seek++ & 1023];
                          }
                          job.Run();
                        };
                        emit(name, "ns/joint", timeit(op, call, J));
                      }});
    }

  // Local to model: qbatch's parent array (chains of 5: joint j continues joint j - 1 unless
  // j % 5 == 0, which hangs off a random earlier joint), the first J joints for J = 64; ozz's
  // depth-first numbering reorders the same tree. Output: ozz's model-space Float4x4 matrices.
  for (int J : {128, 64}) {
    const std::string name = "local to model, " + std::to_string(J) + " joints, 1 instance";
    rows.push_back({name, "ns/joint", [&, J, name](const Options& op) {
                      std::vector<int> order;
                      auto sk = build_skeleton(d.par, J, order);
                      bool same = true;
                      for (int i = 0; i < J; i++) same &= order[static_cast<size_t>(i)] == i;
                      std::fprintf(stderr, "ozz_bench: %s: ozz's joint order %s qbatch's (same tree)\n", name.c_str(),
                                   same ? "is" : "is a depth-first reordering of");
                      auto in = random_pose(J);
                      std::vector<om::Float4x4> out(static_cast<size_t>(J));
                      oa::LocalToModelJob job;
                      job.skeleton = sk.get();
                      job.input = ozz::make_span(in);
                      job.output = ozz::make_span(out);
                      if (!job.Validate()) fail("LocalToModelJob::Validate failed");
                      emit(name, "ns/joint", timeit(op, [&] { job.Run(); }, J));
                    }});
  }

  // LBS, 4 influences, NV vertices, a palette of PJ rigid matrices (model x inverse bind of
  // qbatch's random poses); qbatch's index stream (4 x uint16, 8 bytes) and weight stream (4
  // floats, 16 bytes, of which ozz reads the first 3 and restores the fourth as 1 - sum).
  std::vector<om::Float4x4> palette(PJ);
  for (size_t j = 0; j < PJ; j++) {
    const om::Float4x4 m = om::Float4x4::FromAffine(
        om::simd_float4::Load(d.model_t[j][0], d.model_t[j][1], d.model_t[j][2], 0.0f),
        om::simd_float4::Load(d.model_q[j][0], d.model_q[j][1], d.model_q[j][2], d.model_q[j][3]),
        om::simd_float4::one());
    const om::Float4x4 b = om::Float4x4::FromAffine(
        om::simd_float4::Load(d.bind_t[j][0], d.bind_t[j][1], d.bind_t[j][2], 0.0f),
        om::simd_float4::Load(d.bind_q[j][0], d.bind_q[j][1], d.bind_q[j][2], d.bind_q[j][3]),
        om::simd_float4::one());
    palette[j] = m * om::Invert(b);
  }
  auto skin_base = [&] {
    ozz::geometry::SkinningJob job;
    job.vertex_count = static_cast<int>(NV);
    job.influences_count = 4;
    job.joint_matrices = ozz::make_span(palette);
    job.joint_indices = ozz::make_span(d.jx);
    job.joint_indices_stride = 4 * sizeof(uint16_t);
    job.joint_weights = ozz::make_span(d.wt);
    job.joint_weights_stride = 4 * sizeof(float);
    return job;
  };
  // "SoA" rows: ozz has no planar x[], y[], z[] streams; positions and normals are float3
  // arrays (12-byte stride), as are the outputs.
  for (int normals = 0; normals < 2; normals++) {
    const std::string name = normals ? "LBS 4 infl, positions + normals, SoA" : "LBS 4 infl, positions, SoA";
    rows.push_back({name, "ns/vertex", [&, normals, name](const Options& op) {
                      ozz::geometry::SkinningJob job = skin_base();
                      job.in_positions = ozz::make_span(d.pos), job.in_positions_stride = 12;
                      job.out_positions = ozz::make_span(d.opos), job.out_positions_stride = 12;
                      if (normals) {
                        job.in_normals = ozz::make_span(d.nrm), job.in_normals_stride = 12;
                        job.out_normals = ozz::make_span(d.onrm), job.out_normals_stride = 12;
                      }
                      if (!job.Validate()) fail("SkinningJob::Validate failed");
                      emit(name, "ns/vertex", timeit(op, [&] { job.Run(); }, static_cast<double>(NV)));
                    }});
  }
  // AoS: qbatch's own 48-byte interleaved vertex (position, normal, 4 indices, 4 weights) in and
  // out (only position and normal written), every ozz stream at a 48-byte stride: the same bytes.
  {
    const std::string name = "LBS 4 infl, positions + normals, AoS";
    rows.push_back({name, "ns/vertex", [&, name](const Options& op) {
                      std::vector<Vertex> va(NV), vo(NV);
                      for (size_t v = 0; v < NV; v++) {
                        std::memcpy(va[v].pos, &d.pos[3 * v], 12), std::memcpy(va[v].nrm, &d.nrm[3 * v], 12);
                        std::memcpy(va[v].j, &d.jx[4 * v], 8), std::memcpy(va[v].w, &d.wt[4 * v], 16);
                      }
                      std::memset(vo.data(), 0, NV * sizeof(Vertex));
                      const size_t bytes = NV * sizeof(Vertex);
                      auto fl = [&](std::vector<Vertex>& x, size_t off) {
                        return ozz::span<float>(reinterpret_cast<float*>(reinterpret_cast<char*>(x.data()) + off),
                                                (bytes - off) / sizeof(float));
                      };
                      ozz::geometry::SkinningJob job = skin_base();
                      job.joint_indices = ozz::span<const uint16_t>(va[0].j, (bytes - offsetof(Vertex, j)) / 2);
                      job.joint_indices_stride = sizeof(Vertex);
                      job.joint_weights = fl(va, offsetof(Vertex, w)), job.joint_weights_stride = sizeof(Vertex);
                      job.in_positions = fl(va, offsetof(Vertex, pos)), job.in_positions_stride = sizeof(Vertex);
                      job.in_normals = fl(va, offsetof(Vertex, nrm)), job.in_normals_stride = sizeof(Vertex);
                      job.out_positions = fl(vo, offsetof(Vertex, pos)), job.out_positions_stride = sizeof(Vertex);
                      job.out_normals = fl(vo, offsetof(Vertex, nrm)), job.out_normals_stride = sizeof(Vertex);
                      if (!job.Validate()) fail("SkinningJob::Validate failed");
                      emit(name, "ns/vertex", timeit(op, [&] { job.Run(); }, static_cast<double>(NV)));
                    }});
  }
  // ozz's own AoS habit: 24-byte interleaved position + normal, the index and weight streams
  // apart (8- and 16-byte strides), 24-byte interleaved output (qbatch's row of that name).
  {
    const std::string name = "LBS 4 infl, positions + normals, 24-byte interleaved";
    rows.push_back({name, "ns/vertex", [&, name](const Options& op) {
                      std::vector<float> vi(6 * NV), vo(6 * NV, 0.0f);
                      for (size_t v = 0; v < NV; v++)
                        std::memcpy(&vi[6 * v], &d.pos[3 * v], 12), std::memcpy(&vi[6 * v + 3], &d.nrm[3 * v], 12);
                      ozz::geometry::SkinningJob job = skin_base();
                      job.in_positions = ozz::span<const float>(vi.data(), vi.size()), job.in_positions_stride = 24;
                      job.in_normals = ozz::span<const float>(vi.data() + 3, vi.size() - 3), job.in_normals_stride = 24;
                      job.out_positions = ozz::span<float>(vo.data(), vo.size()), job.out_positions_stride = 24;
                      job.out_normals = ozz::span<float>(vo.data() + 3, vo.size() - 3), job.out_normals_stride = 24;
                      if (!job.Validate()) fail("SkinningJob::Validate failed");
                      emit(name, "ns/vertex", timeit(op, [&] { job.Run(); }, static_cast<double>(NV)));
                    }});
  }

  // Blending: random rest pose and layers, each layer weight 0.5, threshold 0.1; per-joint
  // weights (1 for the first half of the joints, 0.25 for the rest) on the second layer of the
  // "joint weights on one" rows; one additive layer of weight 0.5. The crowd: 16 BlendingJob
  // runs of 64 joints a timed call (every instance its own layers, the rest pose shared).
  struct BlendShape {
    const char* name;
    int J, layers, additive, mask, crowd;
  };
  static const BlendShape shapes[] = {
      {"blend 64 joints x 2 layers", 64, 2, 0, 0, 0},
      {"blend 128 joints x 2 layers", 128, 2, 0, 0, 0},
      {"blend 64 joints x 4 layers", 64, 4, 0, 0, 0},
      {"blend 128 joints x 4 layers", 128, 4, 0, 0, 0},
      {"blend 64 joints x 2, joint weights on one", 64, 2, 0, 1, 0},
      {"blend 128 joints x 2, joint weights on one", 128, 2, 0, 1, 0},
      {"blend 64 joints, 2 layers + 1 additive", 64, 2, 1, 0, 0},
      {"blend 128 joints, 2 layers + 1 additive", 128, 2, 1, 0, 0},
      {"blend crowd 16 inst x 64 joints x 2 layers", 64, 2, 0, 0, 16},
  };
  for (const BlendShape& sh : shapes) {
    const std::string name = sh.name;
    rows.push_back({name, sh.crowd ? "ns/joint-instance" : "ns/joint", [&, sh, name](const Options& op) {
                      const int J = sh.J, N = sh.crowd ? sh.crowd : 1;
                      const auto rest = random_pose(J);
                      std::vector<om::SimdFloat4> jw(static_cast<size_t>(J / 4));
                      for (int b = 0; b < J / 4; b++) {
                        float w[4];
                        for (int l = 0; l < 4; l++) w[l] = 4 * b + l < J / 2 ? 1.0f : 0.25f;
                        jw[static_cast<size_t>(b)] = om::simd_float4::Load(w[0], w[1], w[2], w[3]);
                      }
                      std::vector<std::vector<om::SoaTransform>> poses;  // instance i's layer l at i * L + l
                      const int L = sh.layers + sh.additive;
                      for (int i = 0; i < N; i++)
                        for (int l = 0; l < L; l++) poses.push_back(random_pose(J));
                      std::vector<std::vector<om::SoaTransform>> outs(static_cast<size_t>(N),
                                                                      std::vector<om::SoaTransform>(J / 4));
                      std::vector<oa::BlendingJob::Layer> layers(static_cast<size_t>(N * L));
                      std::vector<oa::BlendingJob> jobs(static_cast<size_t>(N));
                      for (int i = 0; i < N; i++) {
                        for (int l = 0; l < L; l++) {
                          oa::BlendingJob::Layer& ly = layers[static_cast<size_t>(i * L + l)];
                          ly.weight = 0.5f;
                          ly.transform = ozz::make_span(poses[static_cast<size_t>(i * L + l)]);
                          if (sh.mask && l == 1) ly.joint_weights = ozz::make_span(jw);
                        }
                        oa::BlendingJob& job = jobs[static_cast<size_t>(i)];
                        job.threshold = 0.1f;
                        job.layers = ozz::span<const oa::BlendingJob::Layer>(&layers[static_cast<size_t>(i * L)],
                                                                              static_cast<size_t>(sh.layers));
                        if (sh.additive)
                          job.additive_layers = ozz::span<const oa::BlendingJob::Layer>(
                              &layers[static_cast<size_t>(i * L + sh.layers)], static_cast<size_t>(sh.additive));
                        job.rest_pose = ozz::make_span(rest);
                        job.output = ozz::make_span(outs[static_cast<size_t>(i)]);
                        if (!job.Validate()) fail("BlendingJob::Validate failed");
                      }
                      emit(name, sh.crowd ? "ns/joint-instance" : "ns/joint",
                           timeit(op, [&] { for (const auto& job : jobs) job.Run(); }, static_cast<double>(J * N)));
                    }});
  }

  int matched = 0;
  for (const Row& r : rows) matched += wanted(o, r.name);
  if (!matched) {
    std::fprintf(stderr, "ozz_bench: --rows matches no row (ozz_bench --list names them)\n");
    return 2;
  }
  if (list) {
    for (const Row& r : rows)
      if (wanted(o, r.name)) std::printf("%s\n", r.name.c_str());
    return 0;
  }
  std::printf("row,backend,unit,median,min\n");
  for (const Row& r : rows)
    if (wanted(o, r.name)) r.run(o);
  return 0;
}
