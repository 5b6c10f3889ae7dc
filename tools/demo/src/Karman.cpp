// SPDX-License-Identifier: MIT
// Karman vortex street: 2D potential flow past a circular cylinder (uniform stream + doublet)
// plus desingularised point vortices shed alternately from its top and bottom, each with its
// circle-theorem images; particles are carried in 3D with z unchanged. See docs/demos/karman.md.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "FlowMath.h"
#include "Generators.h"

namespace plume::demo {
namespace {

using flow::kPi;

// Units: cylinder radius R = 1, free stream U = 1 along +x, time R/U.
constexpr double kRadius = 1.0;
constexpr double kStream = 1.0;
constexpr double kShedPeriod = 10.0;  // Strouhal number f*2R/U = 0.2
constexpr double kCirculation = 5.0;  // |Gamma| of a grown vortex
constexpr double kCore = 0.4;         // vortex core radius (peak swirl Gamma/(4 pi core))
constexpr double kRampTime = 10.0;    // a new vortex grows to full strength over this age
constexpr double kBirthX = 1.5;       // where the shear layers roll up, just behind the body
constexpr double kBirthY = 1.3;
constexpr double kFadeStart = 40.0;  // vortices fade out over [start, end] in x...
constexpr double kFadeEnd = 50.0;    // ...and are dropped past the end
constexpr double kSpinUp = 30.0;     // shedding runs this long before the first frame
constexpr double kDuration = 30.0;   // first to last frame, whatever the frame count
constexpr double kMaxDt = 0.1;       // substep bound (about 1/25 of a core turnover)
constexpr double kGridStep = 0.1;    // velocity grid spacing, a quarter of the core
constexpr double kNearBody = 1.3;    // exact velocity within this radius of the axis
constexpr double kSeedX = 3.1;       // seed cylinder: axis (kSeedX, 0, z), just past the body
constexpr double kSeedRadius = 2.0;
constexpr double kSeedHalfHeight = 1.5;

struct V2 {
    double x = 0, y = 0;
    friend V2 operator+(const V2& a, const V2& b) { return {a.x + b.x, a.y + b.y}; }
    friend V2 operator*(double s, const V2& a) { return {s * a.x, s * a.y}; }
};

struct Vortex {
    V2 pos;
    double sign = 1;   // +1 counter-clockwise (shed from the bottom), -1 from the top
    double birth = 0;  // shedding time
};

double strength(const Vortex& v, double t) {
    return v.sign * kCirculation * flow::smoothstep((t - v.birth) / kRampTime) *
           (1.0 - flow::smoothstep((v.pos.x - kFadeStart) / (kFadeEnd - kFadeStart)));
}

/// Desingularised point vortices: the field at one instant is the free stream, the doublet
/// and these. Each has the algebraic (Kaufmann-Scully) core, stream function
/// psi = -Gamma/(4 pi) ln(r^2 + core^2).
struct Element {
    double x, y, gamma, core2;
};

/// The elements of vortices `vs` with positions `pos` at time t: vortex k is element k, its
/// image (-Gamma at R^2/conj(z)) element n + k, and all centre images (+Gamma at 0) the last.
/// On the wall |z - z_k| = (|z_k|/R) |z - z_image|, so an image core of core*R/|z_k| keeps
/// psi(vortex) + psi(image) constant there: the desingularised field still has no flow
/// through the wall, which the Lamb-Oseen core would break.
std::vector<Element> elementsOf(const std::vector<Vortex>& vs, const std::vector<V2>& pos,
                                double t) {
    const std::size_t n = vs.size();
    std::vector<Element> e(2 * n + 1);
    double centre = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const double g = strength(vs[k], t);
        const double s = kRadius * kRadius / (pos[k].x * pos[k].x + pos[k].y * pos[k].y);
        e[k] = {pos[k].x, pos[k].y, g, kCore * kCore};
        e[n + k] = {s * pos[k].x, s * pos[k].y, -g, kCore * kCore * s};
        centre += g;
    }
    e[2 * n] = {0.0, 0.0, centre, kCore * kCore};
    return e;
}

/// Velocity at p. A desingularised core induces nothing at its own centre, so a vortex's own
/// element needs no special case when vortices are advected.
V2 velocityAt(const std::vector<Element>& elements, V2 p) {
    // Complex potential U (z + R^2/z): conjugate velocity U (1 - R^2/z^2).
    const double r2 = p.x * p.x + p.y * p.y;
    const double inv4 = kRadius * kRadius / (r2 * r2);
    V2 u{kStream * (1.0 - (p.x * p.x - p.y * p.y) * inv4), -kStream * 2.0 * p.x * p.y * inv4};
    for (const Element& e : elements) {
        const double dx = p.x - e.x, dy = p.y - e.y;
        const double f = e.gamma / (2.0 * kPi * (dx * dx + dy * dy + e.core2));
        u.x -= f * dy;
        u.y += f * dx;
    }
    return u;
}

/// The shed vortices. A growing vortex stays at its roll-up point, as it is still being fed by
/// its shear layer; that pair of bound, alternately growing vortices is what turns the flow
/// right behind the body back towards it. Once grown, a vortex is advected (RK4) by the free
/// stream, the other vortices and all images, its own image included.
class Wake {
  public:
    explicit Wake(double t) : time_(t), nextShed_(t) {}

    double time() const { return time_; }
    std::vector<Element> elements() const { return elementsOf(vortices_, positions(), time_); }

    void advance(double dt) {
        const std::size_t n = vortices_.size();
        auto rates = [&](const std::vector<V2>& pos, double t) {
            const std::vector<Element> e = elementsOf(vortices_, pos, t);
            std::vector<V2> r(n);
            for (std::size_t k = 0; k < n; ++k)
                if (t - vortices_[k].birth >= kRampTime) r[k] = velocityAt(e, pos[k]);
            return r;
        };
        auto offset = [&](const std::vector<V2>& base, double h, const std::vector<V2>& k) {
            std::vector<V2> out(n);
            for (std::size_t i = 0; i < n; ++i) out[i] = base[i] + h * k[i];
            return out;
        };
        const std::vector<V2> p0 = positions();
        const std::vector<V2> k1 = rates(p0, time_);
        const std::vector<V2> k2 = rates(offset(p0, 0.5 * dt, k1), time_ + 0.5 * dt);
        const std::vector<V2> k3 = rates(offset(p0, 0.5 * dt, k2), time_ + 0.5 * dt);
        const std::vector<V2> k4 = rates(offset(p0, dt, k3), time_ + dt);
        for (std::size_t i = 0; i < n; ++i)
            vortices_[i].pos = p0[i] + (dt / 6.0) * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        time_ += dt;
        std::erase_if(vortices_, [](const Vortex& v) { return v.pos.x > kFadeEnd; });
        shed();
    }

    /// Sheds every vortex due by now: alternately top (clockwise) and bottom, each half period.
    void shed() {
        while (nextShed_ <= time_ + 1e-9) {
            const double side = (shedCount_++ % 2 == 0) ? 1.0 : -1.0;
            vortices_.push_back({{kBirthX, side * kBirthY}, -side, nextShed_});
            nextShed_ += 0.5 * kShedPeriod;
        }
    }

  private:
    std::vector<V2> positions() const {
        std::vector<V2> p(vortices_.size());
        for (std::size_t k = 0; k < p.size(); ++k) p[k] = vortices_[k].pos;
        return p;
    }

    std::vector<Vortex> vortices_;
    double time_;
    double nextShed_;
    std::size_t shedCount_ = 0;
};

/// The velocity at one instant, sampled on a grid over the particles' bounding box and
/// interpolated bilinearly; exact near the body (where the grid would straddle the wall) and
/// outside the box.
class VelocityGrid {
  public:
    VelocityGrid(std::vector<Element> elements, double x0, double y0, std::size_t nx,
                 std::size_t ny)
        : elements_(std::move(elements)), x0_(x0), y0_(y0), nx_(nx), ny_(ny), uv_(2 * nx * ny) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ny_), [&](const auto& rows) {
            for (std::size_t j = rows.begin(); j != rows.end(); ++j)
                for (std::size_t i = 0; i < nx_; ++i) {
                    const V2 p{x0_ + kGridStep * static_cast<double>(i),
                               y0_ + kGridStep * static_cast<double>(j)};
                    // Nodes deep inside the body are never interpolated from (kNearBody is
                    // evaluated exactly); skipping them avoids the doublet's singularity.
                    const V2 u = p.x * p.x + p.y * p.y < 0.25 ? V2{} : velocityAt(elements_, p);
                    uv_[2 * (j * nx_ + i)] = static_cast<float>(u.x);
                    uv_[2 * (j * nx_ + i) + 1] = static_cast<float>(u.y);
                }
        });
    }

    V2 operator()(V2 p) const {
        const double gx = (p.x - x0_) * (1.0 / kGridStep), gy = (p.y - y0_) * (1.0 / kGridStep);
        if (p.x * p.x + p.y * p.y < kNearBody * kNearBody || !(gx >= 0) || !(gy >= 0) ||
            gx >= static_cast<double>(nx_ - 1) || gy >= static_cast<double>(ny_ - 1))
            return velocityAt(elements_, p);
        const auto i = static_cast<std::size_t>(gx), j = static_cast<std::size_t>(gy);
        const double fx = gx - static_cast<double>(i), fy = gy - static_cast<double>(j);
        const float* a = &uv_[2 * (j * nx_ + i)];
        const float* b = a + 2 * nx_;
        auto lerp2 = [&](int c) {
            const double lo = a[c] + fx * (a[c + 2] - a[c]);
            const double hi = b[c] + fx * (b[c + 2] - b[c]);
            return lo + fy * (hi - lo);
        };
        return {lerp2(0), lerp2(1)};
    }

  private:
    std::vector<Element> elements_;
    double x0_, y0_;
    std::size_t nx_, ny_;
    std::vector<float> uv_;
};

struct Box {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
};

Box boundsOf(const std::vector<V2>& pts) {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, pts.size()), Box{},
        [&](const auto& r, Box b) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                b.x0 = std::min(b.x0, pts[i].x);
                b.y0 = std::min(b.y0, pts[i].y);
                b.x1 = std::max(b.x1, pts[i].x);
                b.y1 = std::max(b.y1, pts[i].y);
            }
            return b;
        },
        [](Box a, const Box& b) {
            return Box{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
                       std::max(a.y1, b.y1)};
        });
}

/// A grid on lattice multiples of kGridStep covering `box` grown by `pad`.
VelocityGrid gridOver(const Box& box, double pad, std::vector<Element> elements) {
    const double x0 = std::floor((box.x0 - pad) / kGridStep) * kGridStep;
    const double y0 = std::floor((box.y0 - pad) / kGridStep) * kGridStep;
    const auto nx = static_cast<std::size_t>(std::ceil((box.x1 + pad - x0) / kGridStep)) + 2;
    const auto ny = static_cast<std::size_t>(std::ceil((box.y1 + pad - y0) / kGridStep)) + 2;
    return VelocityGrid(std::move(elements), x0, y0, nx, ny);
}

/// Keeps particles out of the body: RK4 steps may cut across the wall where it curves.
V2 outsideBody(V2 p) {
    const double r = std::sqrt(p.x * p.x + p.y * p.y);
    const double minR = kRadius * (1.0 + 1e-4);
    if (r >= minR) return p;
    return (minR / r) * p;
}

}  // namespace

SeedRegion generateKarman(const DemoOptions& options, const FrameSink& sink) {
    flow::checkOptions(options.particles, options.steps, "karman");
    const std::size_t n = options.particles;
    const flow::FrameClock clock(options.steps, kDuration, kMaxDt);

    std::vector<V2> pos(n);
    std::vector<float> xyz(3 * n), vel(3 * n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        flow::ParticleRng rng(options.seed, i);
        const double r = kSeedRadius * std::sqrt(rng.uniform());
        const double phi = 2.0 * kPi * rng.uniform();
        pos[i] = {kSeedX + r * std::cos(phi), r * std::sin(phi)};
        xyz[3 * i + 2] = static_cast<float>(kSeedHalfHeight * (2.0 * rng.uniform() - 1.0));
    });

    Wake wake(-kSpinUp);
    wake.shed();
    const double spinDt = kSpinUp / std::ceil(kSpinUp / kMaxDt);
    while (wake.time() < -0.5 * spinDt) wake.advance(spinDt);

    auto emit = [&](std::size_t frame, const VelocityGrid& field) {
        tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
            const V2 u = field(pos[i]);
            xyz[3 * i] = static_cast<float>(pos[i].x);
            xyz[3 * i + 1] = static_cast<float>(pos[i].y);
            vel[3 * i] = static_cast<float>(u.x);
            vel[3 * i + 1] = static_cast<float>(u.y);
            vel[3 * i + 2] = 0.0f;
        });
        sink(Frame{clock.frameDt * static_cast<double>(frame), xyz, vel});
        if (options.progress) options.progress(frame + 1, options.steps);
    };

    // Particles move at most a few U per unit time, so a grid over their box padded by this
    // still holds them for the substep it is built for and the next one, where it is reused as
    // the start; anything off the grid is evaluated exactly, so this only matters for speed.
    const double pad = 8.0 * kStream * clock.dt + 2.0 * kGridStep;
    VelocityGrid now = gridOver(boundsOf(pos), pad, wake.elements());
    emit(0, now);
    for (std::size_t frame = 1; frame < options.steps; ++frame) {
        for (std::size_t s = 0; s < clock.substeps; ++s) {
            const Box box = boundsOf(pos);
            wake.advance(0.5 * clock.dt);
            const VelocityGrid mid = gridOver(box, pad, wake.elements());
            wake.advance(0.5 * clock.dt);
            VelocityGrid end = gridOver(box, pad, wake.elements());
            tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
                pos[i] = outsideBody(flow::rk4Step(pos[i], clock.dt, now, mid, end));
            });
            now = std::move(end);
        }
        emit(frame, now);
    }

    char detail[200];
    std::snprintf(detail, sizeof detail,
                  "cylinder: axis along z through (%.2f, 0), radius %.2f, z in [%.2f, %.2f]; "
                  "obstacle: radius %.2f cylinder on the z axis",
                  kSeedX, kSeedRadius, -kSeedHalfHeight, kSeedHalfHeight, kRadius);
    return {"cylinder", kPi * kSeedRadius * kSeedRadius * 2.0 * kSeedHalfHeight, detail};
}

}  // namespace plume::demo
