// SPDX-License-Identifier: MIT
#include "plume/cache/ParticleSet.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "plume/Error.h"
#include "plume/ingest/ParticleStep.h"

namespace plume::cache {

namespace {

struct Selector {
    std::string name;
    int component = -1;  // -1: magnitude of all components
};

Selector parseSelector(const std::string& text) {
    Selector s{text, -1};
    const auto open = text.find('[');
    if (open != std::string::npos) {
        if (text.back() != ']' || open == 0)
            throw plume::Error("attribute '" + text + "': expected NAME or NAME[k]");
        s.name = text.substr(0, open);
        const std::string digits = text.substr(open + 1, text.size() - open - 2);
        if (digits.empty() || digits.size() > 2 ||
            !std::all_of(digits.begin(), digits.end(), ::isdigit))
            throw plume::Error("attribute '" + text + "': the component must be a small number");
        s.component = std::stoi(digits);
    }
    return s;
}

const ingest::AttributeData& find(const ingest::ParticleStep& step, const std::string& name,
                                  const char* role) {
    const ingest::AttributeData* a = step.attribute(name);
    if (!a)
        throw plume::Error(std::string(role) + " attribute '" + name + "' is not in step " +
                           std::to_string(step.index));
    if (a->values.size() != step.count() * std::size_t(a->components))
        throw plume::Error(std::string(role) + " attribute '" + name + "' has " +
                           std::to_string(a->values.size()) + " values for " +
                           std::to_string(step.count()) + " particles");
    return *a;
}

std::vector<float> scalar(const ingest::ParticleStep& step, const std::string& text,
                          const char* role) {
    const Selector sel = parseSelector(text);
    const ingest::AttributeData& a = find(step, sel.name, role);
    const std::size_t n = step.count(), c = std::size_t(a.components);
    if (sel.component >= a.components)
        throw plume::Error(std::string(role) + " attribute '" + text + "': '" + sel.name +
                           "' has " + std::to_string(a.components) + " components");
    std::vector<float> out(n);
    if (sel.component >= 0 || c == 1) {
        const std::size_t k = sel.component >= 0 ? std::size_t(sel.component) : 0;
        for (std::size_t i = 0; i < n; ++i) out[i] = a.values[i * c + k];
    } else {
        for (std::size_t i = 0; i < n; ++i) {
            double s = 0;
            for (std::size_t k = 0; k < c; ++k)
                s += double(a.values[i * c + k]) * a.values[i * c + k];
            out[i] = float(std::sqrt(s));
        }
    }
    return out;
}

}  // namespace

std::vector<std::string> attributesToRead(const ParticleRequest& r) {
    std::vector<std::string> names;
    for (const std::string* t : {&r.colour, &r.radius, &r.tensor})
        if (!t->empty()) {
            const std::string n = parseSelector(*t).name;
            if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
        }
    return names;
}

Eigen3 symmetricEigen(const std::array<double, 9>& t) noexcept {
    // Cyclic Jacobi on the symmetrised matrix; V accumulates the rotations (columns =
    // eigenvectors). Converges in a handful of sweeps for 3x3.
    double a[3][3], v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            a[i][j] = 0.5 * (t[std::size_t(3 * i + j)] + t[std::size_t(3 * j + i)]);
    for (int sweep = 0; sweep < 32; ++sweep) {
        const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        if (!(off > 1e-30 * (a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2]) + 1e-300))
            break;
        for (int p = 0; p < 2; ++p)
            for (int q = p + 1; q < 3; ++q) {
                if (a[p][q] == 0) continue;
                const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
                const double tt =
                    (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
                const double c = 1 / std::sqrt(tt * tt + 1), s = tt * c;
                for (int k = 0; k < 3; ++k) {  // A <- A J (columns p, q)
                    const double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq, a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; ++k) {  // A <- J^T A (rows p, q)
                    const double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk, a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; ++k) {
                    const double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq, v[k][q] = s * vkp + c * vkq;
                }
            }
    }
    Eigen3 e{};
    for (int col = 0; col < 3; ++col) {
        e.values[std::size_t(col)] = a[col][col];
        for (int k = 0; k < 3; ++k) e.vectors[std::size_t(3 * col + k)] = v[k][col];
    }
    return e;
}

ParticleSet makeParticleSet(const ingest::ParticleStep& step, const ParticleRequest& request,
                            const std::array<double, 3>& frameOrigin, float spacing) {
    ParticleSet p;
    const std::size_t n = step.count();
    p.count = n;
    p.spacing = spacing;
    p.ids = step.ids;
    p.xyz.resize(3 * n);
    const double shift[3] = {step.origin.x - frameOrigin[0], step.origin.y - frameOrigin[1],
                             step.origin.z - frameOrigin[2]};
    float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max()};
    float hi[3] = {-lo[0], -lo[1], -lo[2]};
    for (std::size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) {
            const float x = float(double(step.offsets[3 * i + std::size_t(a)]) + shift[a]);
            p.xyz[3 * i + std::size_t(a)] = x;
            lo[a] = std::min(lo[a], x), hi[a] = std::max(hi[a], x);
        }
    if (n) p.lo = {lo[0], lo[1], lo[2]}, p.hi = {hi[0], hi[1], hi[2]};

    if (!request.colour.empty()) {
        p.colourName = request.colour;
        p.colour = scalar(step, request.colour, "colour");
        float cmin = std::numeric_limits<float>::max(), cmax = -cmin;
        for (float c : p.colour)
            if (std::isfinite(c))
                cmin = std::min(cmin, c), cmax = std::max(cmax, c);
            else
                ++p.nonFinite;
        if (cmin <= cmax) p.colourRange = {cmin, cmax};
    }
    if (!request.radius.empty()) {
        p.radius = scalar(step, request.radius, "radius");
        for (float& r : p.radius)  // a radius must be a finite size: anything else is not drawn
            if (!(std::isfinite(r) && r > 0)) r = 0, ++p.nonFinite;
    }
    if (!request.tensor.empty()) {
        const ingest::AttributeData& a = find(step, request.tensor, "tensor");
        if (a.components != 6 && a.components != 9)
            throw plume::Error("tensor attribute '" + request.tensor + "' has " +
                               std::to_string(a.components) + " components (6 or 9 expected)");
        const std::size_t c = std::size_t(a.components);
        p.axes.resize(9 * n);
        std::vector<Eigen3> eig(n);
        std::vector<double> largest(n);
        for (std::size_t i = 0; i < n; ++i) {
            const float* v = &a.values[i * c];
            std::array<double, 9> t;
            if (c == 6)
                t = {v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5]};
            else
                for (std::size_t k = 0; k < 9; ++k) t[k] = v[k];
            bool finite = true;
            for (double x : t) finite &= std::isfinite(x);
            if (!finite) ++p.nonFinite;
            // A NaN/Inf tensor is drawn as a sphere (the identity), not dropped.
            eig[i] = finite ? symmetricEigen(t) : Eigen3{{1, 0, 0, 0, 1, 0, 0, 0, 1}, {1, 1, 1}};
            for (double l : eig[i].values) largest[i] = std::max(largest[i], std::abs(l));
        }
        // One scale for the whole step (the median largest |eigenvalue| is one sphere radius),
        // so the glyphs' sizes compare between particles.
        std::vector<double> sorted = largest;
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(n / 2), sorted.end());
        const double median = n ? sorted[n / 2] : 1.0;
        const double scale = median > 0 && std::isfinite(median) ? 1.0 / median : 1.0;
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t col = 0; col < 3; ++col) {
                const double len = std::clamp(std::abs(eig[i].values[col]) * scale, 0.05, 4.0);
                for (std::size_t k = 0; k < 3; ++k)
                    p.axes[9 * i + 3 * col + k] = float(eig[i].vectors[3 * col + k] * len);
            }
    }
    return p;
}

}  // namespace plume::cache
