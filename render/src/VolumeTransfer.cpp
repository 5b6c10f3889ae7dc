// SPDX-License-Identifier: MIT
#include "VolumeTransfer.h"

#include <algorithm>
#include <cmath>

#include "BrickParts.h"
#include "BrickVolume.h"
#include "plume/Error.h"

namespace plume::render {

namespace {

constexpr double kMaxAlpha = 0.999999;  // as the shader clamps before the step correction

double extinction(double rho, const EmphasisRange& e) {  // per voxel
    return -std::log1p(-std::min(emphasisAlpha(rho, e), kMaxAlpha));
}

}  // namespace

PreintegrationTable buildPreintegrationTable(const ColourMap& map, const EmphasisRange& e,
                                             double step, int n) {
    if (n < 2) throw plume::Error("the pre-integration table needs at least 2 entries per axis");
    if (!(step > 0) || !std::isfinite(step))
        throw plume::Error("the pre-integration step must be positive");
    PreintegrationTable t;
    t.n = n, t.step = step;
    t.rgba.assign(std::size_t(4) * std::size_t(n) * std::size_t(n), 0.0f);
    const std::size_t un = std::size_t(n);
    std::vector<double> tau(un);
    std::vector<std::array<double, 3>> c(un);
    for (std::size_t k = 0; k < un; ++k) {
        const double rho = double(k) / double(n - 1);
        tau[k] = extinction(rho, e);
        const auto m = map.at(rho);
        c[k] = {m[0], m[1], m[2]};
    }
    // Node interval k (between nodes k and k + 1): its mean extinction (trapezoid) and its
    // extinction-weighted mean colour.
    std::vector<double> tauMean(un - 1);
    std::vector<std::array<double, 3>> cMean(un - 1);
    for (std::size_t k = 0; k + 1 < un; ++k) {
        tauMean[k] = 0.5 * (tau[k] + tau[k + 1]);
        const double w = tau[k] + tau[k + 1];
        for (int ch = 0; ch < 3; ++ch)
            cMean[k][std::size_t(ch)] =
                w > 0
                    ? (tau[k] * c[k][std::size_t(ch)] + tau[k + 1] * c[k + 1][std::size_t(ch)]) / w
                    : 0.5 * (c[k][std::size_t(ch)] + c[k + 1][std::size_t(ch)]);
    }
    auto store = [&](std::size_t front, std::size_t back, const double rgb[3], double a) {
        float* out = &t.rgba[4 * (back * un + front)];
        for (int ch = 0; ch < 3; ++ch) out[ch] = float(rgb[ch]);
        out[3] = float(a);
    };
    for (std::size_t i = 0; i < un; ++i) {  // constant density: one interval of the whole step
        const double a = -std::expm1(-tau[i] * step);
        const double rgb[3] = {c[i][0] * a, c[i][1] * a, c[i][2] * a};
        store(i, i, rgb, a);
    }
    // A segment spanning d node intervals crosses each over step / d voxels: the transmittance
    // of every interval at that length once per d (n^2 exponentials), then each segment is a
    // front-to-back composite of its intervals.
    std::vector<double> trans(un - 1);
    for (std::size_t d = 1; d < un; ++d) {
        const double len = step / double(d);
        for (std::size_t k = 0; k + 1 < un; ++k) trans[k] = std::exp(-tauMean[k] * len);
        for (std::size_t lo = 0; lo + d < un; ++lo) {
            for (int dir = 0; dir < 2; ++dir) {  // rising (front lo) and falling (front lo + d)
                double rgb[3] = {0, 0, 0}, alpha = 0;
                for (std::size_t s = 0; s < d; ++s) {
                    const std::size_t k = dir == 0 ? lo + s : lo + d - 1 - s;
                    const double a = (1.0 - trans[k]) * (1.0 - alpha);
                    for (int ch = 0; ch < 3; ++ch) rgb[ch] += a * cMean[k][std::size_t(ch)];
                    alpha += a;
                }
                if (dir == 0)
                    store(lo, lo + d, rgb, alpha);
                else
                    store(lo + d, lo, rgb, alpha);
            }
        }
    }
    return t;
}

std::array<double, 4> PreintegrationTable::at(double front, double back) const noexcept {
    auto coord = [&](double v, int& i0, double& f) {
        const double x = std::clamp(std::isnan(v) ? 0.0 : v, 0.0, 1.0) * double(n - 1);
        i0 = std::min(int(x), n - 2);
        f = x - i0;
    };
    int x0, y0;
    double fx, fy;
    coord(front, x0, fx), coord(back, y0, fy);
    std::array<double, 4> r{0, 0, 0, 0};
    for (int corner = 0; corner < 4; ++corner) {
        const int dx = corner & 1, dy = corner >> 1;
        const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
        const float* v = &rgba[4 * (std::size_t(y0 + dy) * std::size_t(n) + std::size_t(x0 + dx))];
        for (int ch = 0; ch < 4; ++ch) r[std::size_t(ch)] += w * v[ch];
    }
    return r;
}

std::array<double, 4> integrateSegment(const ColourMap& map, const EmphasisRange& e, double step,
                                       double front, double back, int substeps) {
    std::array<double, 4> r{0, 0, 0, 0};
    for (int s = 0; s < substeps; ++s) {
        const double rho = std::clamp(front + (back - front) * (s + 0.5) / substeps, 0.0, 1.0);
        const double a =
            (1.0 - r[3]) *
            (1.0 - std::pow(1.0 - std::min(emphasisAlpha(rho, e), kMaxAlpha), step / substeps));
        const auto c = map.at(rho);
        for (int ch = 0; ch < 3; ++ch) r[std::size_t(ch)] += a * c[std::size_t(ch)];
        r[3] += a;
    }
    return r;
}

namespace {

std::array<double, 2> openInterval(double f0, double f1, double lo,
                                   double hi) {  // {s : lo < f(s) < hi}
    const double df = f1 - f0;
    if (std::abs(df) < 1e-12)
        return f0 > lo && f0 < hi ? std::array<double, 2>{0, 1} : std::array<double, 2>{1, 0};
    const double a = (lo - f0) / df, b = (hi - f0) / df;
    return {std::min(a, b), std::max(a, b)};
}

}  // namespace

double silhouetteStart(double rhoFront, double rhoBack, double dotFront, double dotBack,
                       const EmphasisRange& e, double threshold) noexcept {
    const auto r = openInterval(rhoFront, rhoBack, e.rhoMin, e.rhoMax);
    const auto d = openInterval(dotFront, dotBack, -threshold, threshold);
    const double start = std::max({r[0], d[0], 0.0}), end = std::min({r[1], d[1], 1.0});
    return start < end ? start : -1.0;
}

bool silhouetteCandidate(double rhoFront, double rhoBack, double dotFront, double dotBack,
                         const EmphasisRange& e, double threshold) noexcept {
    const double mr = 0.5 * std::abs(rhoBack - rhoFront) + 0.02,
                 md = 0.5 * std::abs(dotBack - dotFront) + 0.1;
    return std::min(rhoFront, rhoBack) - mr < e.rhoMax &&
           std::max(rhoFront, rhoBack) + mr > e.rhoMin &&
           std::min(dotFront, dotBack) - md < threshold &&
           std::max(dotFront, dotBack) + md > -threshold;
}

namespace {

// Eq. 3's maximum over [lo, hi] in O(1) per query: a sparse table over 1025 nodes, plus both
// ends exactly (the nodes between them, at 1/1024, catch the interior maxima).
class AlphaRangeMax {
  public:
    explicit AlphaRangeMax(const EmphasisRange& e) : mE(e) {
        mLevels.emplace_back(kNodes);
        for (int k = 0; k < kNodes; ++k)
            mLevels[0][std::size_t(k)] = emphasisAlpha(double(k) / (kNodes - 1), e);
        for (int w = 1; 2 * w <= kNodes; w *= 2) {
            const std::vector<double>& prev = mLevels.back();
            std::vector<double> next(prev.size() - std::size_t(w));
            for (std::size_t k = 0; k < next.size(); ++k)
                next[k] = std::max(prev[k], prev[k + std::size_t(w)]);
            mLevels.push_back(std::move(next));
        }
    }
    double operator()(double lo, double hi) const {
        lo = std::clamp(lo, 0.0, 1.0), hi = std::clamp(hi, lo, 1.0);
        double m = std::max(emphasisAlpha(lo, mE), emphasisAlpha(hi, mE));
        const int a = int(std::ceil(lo * (kNodes - 1))), b = int(std::floor(hi * (kNodes - 1)));
        if (a <= b) {
            int level = 0;
            while ((2 << level) <= b - a + 1) ++level;
            const std::vector<double>& row = mLevels[std::size_t(level)];
            m = std::max({m, row[std::size_t(a)], row[std::size_t(b - (1 << level) + 1)]});
        }
        return m;
    }

  private:
    static constexpr int kNodes = 1025;
    EmphasisRange mE;
    std::vector<std::vector<double>> mLevels;
};

constexpr double kLongestChord = 13.856406460551018;  // 8 sqrt(3) voxels

}  // namespace

double blockOpacityBound(double lo, double hi, const EmphasisRange& e) {
    const double a = AlphaRangeMax(e)(lo, hi);
    return 1.0 - std::pow(1.0 - std::min(a, 1.0), kLongestChord);
}

std::vector<std::uint8_t> transparentParts(const BrickPartRanges& r, const EmphasisRange& e,
                                           double invReference, double threshold) {
    std::vector<std::uint8_t> out(r.slots(), 0);
    if (out.empty()) return out;
    const AlphaRangeMax range(e);
    for (std::size_t s = 0; s < out.size(); ++s) {
        std::uint8_t mask = 0;
        for (std::size_t p = 0; p < 8; ++p) {
            const double lo = double(r.lo[8 * s + p]) * invReference,
                         hi = double(r.hi[8 * s + p]) * invReference;
            const double a = range(lo, hi);
            const double bound = 1.0 - std::pow(1.0 - std::min(a, 1.0), kLongestChord);
            if (threshold > 0 ? bound < threshold : a <= 0.0) mask |= std::uint8_t(1u << p);
        }
        out[s] = mask;
    }
    return out;
}

std::vector<std::uint8_t> transparentBricks(const BrickVolume& v, const EmphasisRange& e,
                                            double invReference, double threshold) {
    std::vector<std::uint8_t> out =
        transparentParts(brickPartRanges(v), e, invReference, threshold);
    for (std::uint8_t& m : out) m = m == 0xff;
    return out;
}

}  // namespace plume::render
