// SPDX-License-Identifier: MIT
// The dam-break SPH run: Tait WCSPH, Wendland kernel, mirror walls, velocity Verlet.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "SphModel.h"

namespace plume::demo {
namespace {

constexpr std::uint32_t kImage = std::numeric_limits<std::uint32_t>::max();

/// A particle or a mirror image as the neighbour loop reads it, stored in cell order.
struct Entry {
    double x[3];
    double v[3];
    double rho;
    double invRho;
    double pOverRho2;
};

class Solver {
  public:
    explicit Solver(const SphParams& params);
    SphFrames run();

  private:
    void buildNeighbours(const std::vector<double>& pos, const std::vector<double>& vel,
                         const std::vector<double>& rho);
    void computeRates();
    void step(double dt);
    double stableStep() const;
    int cellCoord(double x, int axis) const;
    void record(SphFrames& frames, std::size_t frame) const;

    const SphParams mP;
    const std::array<double, 3> mTank;
    const double mH, mInvH, mSupport, mMass, mTaitB, mEta2;
    const WendlandKernel mKernel;
    std::size_t mN = 0;
    std::vector<double> mPos, mVel, mRho, mAcc, mDrho, mVelPredicted, mRhoPredicted;

    // Cells of size h over the tank grown by 2h, so mirror images have cells too; a 5x5x5
    // block of them holds the support with less waste than 3x3x3 cells of size 2h.
    std::array<int, 3> mCells{};
    std::vector<Entry> mEntries, mUnsorted;
    std::vector<double> mEntryPos;  // positions again, packed for the neighbour scan
    std::vector<std::uint32_t> mOwner, mUnsortedOwner, mCellOf, mCellStart, mRealOrder;
};

Solver::Solver(const SphParams& params)
    : mP(params),
      mTank(params.tank()),
      mH(params.h()),
      mInvH(1.0 / params.h()),
      mSupport(params.support()),
      mMass(params.restDensity * params.spacing * params.spacing * params.spacing),
      mTaitB(params.restDensity * params.soundSpeed * params.soundSpeed / 7.0),
      mEta2(0.01 * params.h() * params.h()),
      mKernel(params.h()) {
    for (int a = 0; a < 3; ++a)
        mCells[a] = static_cast<int>(std::ceil((mTank[a] + 2.0 * mSupport) / mH));
    mCellStart.resize(static_cast<std::size_t>(mCells[0]) * mCells[1] * mCells[2] + 1);

    // A lattice at rest in hydrostatic balance: rho from inverting the Tait equation.
    const auto n = params.lattice();
    mN = params.particleCount();
    for (std::size_t k = 0; k < n[2]; ++k)
        for (std::size_t j = 0; j < n[1]; ++j)
            for (std::size_t i = 0; i < n[0]; ++i) {
                const double z = (static_cast<double>(k) + 0.5) * params.spacing;
                mPos.insert(mPos.end(), {(static_cast<double>(i) + 0.5) * params.spacing,
                                         (static_cast<double>(j) + 0.5) * params.spacing, z});
                const double p = params.restDensity * params.gravity * (params.columnZ - z);
                mRho.push_back(params.restDensity * std::pow(1.0 + p / mTaitB, 1.0 / 7.0));
            }
    mVel.assign(3 * mN, 0.0);
    mAcc.assign(3 * mN, 0.0);
    mDrho.assign(mN, 0.0);
}

int Solver::cellCoord(double x, int axis) const {
    // Truncation is floor for the positive values that matter; anything below is clamped.
    const int c = static_cast<int>((x + mSupport) * mInvH);
    return std::clamp(c, 0, mCells[axis] - 1);
}

void Solver::buildNeighbours(const std::vector<double>& pos, const std::vector<double>& vel,
                             const std::vector<double>& rho) {
    mUnsorted.clear();
    mUnsortedOwner.clear();
    for (std::size_t i = 0; i < mN; ++i) {
        const double r = rho[i];
        const double x = r / mP.restDensity, x2 = x * x, x6 = x2 * x2 * x2;
        const double pOverRho2 = mTaitB * (x6 * x - 1.0) / (r * r);
        const double* p = &pos[3 * i];
        const double* v = &vel[3 * i];
        mUnsorted.push_back({{p[0], p[1], p[2]}, {v[0], v[1], v[2]}, r, 1.0 / r, pOverRho2});
        mUnsortedOwner.push_back(static_cast<std::uint32_t>(i));
        forEachMirror(mTank, mSupport, p, v, [&](const double* q, const double* u) {
            mUnsorted.push_back({{q[0], q[1], q[2]}, {u[0], u[1], u[2]}, r, 1.0 / r, pOverRho2});
            mUnsortedOwner.push_back(kImage);
        });
    }

    // Stable counting sort by cell: the order within a cell is the generation order, so the
    // neighbour sums below never depend on thread scheduling.
    const std::size_t count = mUnsorted.size();
    mCellOf.resize(count);
    std::fill(mCellStart.begin(), mCellStart.end(), 0u);
    for (std::size_t e = 0; e < count; ++e) {
        const double* x = mUnsorted[e].x;
        const auto c = static_cast<std::uint32_t>(
            cellCoord(x[0], 0) + mCells[0] * (cellCoord(x[1], 1) + mCells[1] * cellCoord(x[2], 2)));
        mCellOf[e] = c;
        ++mCellStart[c + 1];
    }
    for (std::size_t c = 1; c < mCellStart.size(); ++c) mCellStart[c] += mCellStart[c - 1];
    std::vector<std::uint32_t> cursor(mCellStart.begin(), mCellStart.end() - 1);
    mEntries.resize(count);
    mEntryPos.resize(3 * count);
    mOwner.resize(count);
    for (std::size_t e = 0; e < count; ++e) {
        const std::uint32_t s = cursor[mCellOf[e]]++;
        mEntries[s] = mUnsorted[e];
        mOwner[s] = mUnsortedOwner[e];
        for (int c = 0; c < 3; ++c) mEntryPos[3 * s + c] = mUnsorted[e].x[c];
    }
    mRealOrder.clear();
    for (std::size_t s = 0; s < count; ++s)
        if (mOwner[s] != kImage) mRealOrder.push_back(static_cast<std::uint32_t>(s));
}

void Solver::computeRates() {
    const double support2 = mSupport * mSupport;
    const double viscous = mP.viscosity * mP.soundSpeed * mH;
    const double diffusive = 2.0 * mP.diffusion * mH * mP.soundSpeed * mMass;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mRealOrder.size(), 64), [&](auto r) {
        // Neighbours are first gathered without a branch (the in-support test is a coin toss
        // for the predictor), then summed in the same fixed order.
        constexpr std::uint32_t kChunk = 256;
        std::uint32_t near[kChunk];
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
            const std::uint32_t s = mRealOrder[k];
            const Entry& a = mEntries[s];
            double acc[3] = {0.0, 0.0, -mP.gravity};
            double drho = 0.0;
            std::uint32_t count = 0;
            const auto sum = [&] {
                for (std::uint32_t n = 0; n < count; ++n) {
                    const Entry& b = mEntries[near[n]];
                    const double dx = a.x[0] - b.x[0], dy = a.x[1] - b.x[1];
                    const double dz = a.x[2] - b.x[2];
                    const double r2 = dx * dx + dy * dy + dz * dz;
                    const double gradW = mKernel.gradientOverR(std::sqrt(r2));
                    const double vr =
                        (a.v[0] - b.v[0]) * dx + (a.v[1] - b.v[1]) * dy + (a.v[2] - b.v[2]) * dz;
                    // One division serves the viscosity and the diffusion term.
                    const double rhoSum = a.rho + b.rho;
                    const double inv = 1.0 / ((r2 + mEta2) * rhoSum);
                    // Monaghan's viscosity acts only between approaching particles.
                    const double pi = vr < 0.0 ? -2.0 * viscous * vr * inv : 0.0;
                    const double f = -mMass * (a.pOverRho2 + b.pOverRho2 + pi) * gradW;
                    acc[0] += f * dx;
                    acc[1] += f * dy;
                    acc[2] += f * dz;
                    // Continuity plus the delta-SPH diffusion that keeps pressure smooth.
                    drho +=
                        (mMass * vr - diffusive * (b.rho - a.rho) * r2 * rhoSum * inv * b.invRho) *
                        gradW;
                }
                count = 0;
            };
            const int cx = cellCoord(a.x[0], 0), cy = cellCoord(a.x[1], 1);
            const int cz = cellCoord(a.x[2], 2);
            for (int z = std::max(cz - 2, 0); z <= std::min(cz + 2, mCells[2] - 1); ++z)
                for (int y = std::max(cy - 2, 0); y <= std::min(cy + 2, mCells[1] - 1); ++y) {
                    const int row = mCells[0] * (y + mCells[1] * z);
                    const std::uint32_t begin = mCellStart[row + std::max(cx - 2, 0)];
                    const std::uint32_t end = mCellStart[row + std::min(cx + 2, mCells[0] - 1) + 1];
                    for (std::uint32_t j = begin; j < end; ++j) {
                        const double* q = &mEntryPos[3 * j];
                        const double dx = a.x[0] - q[0], dy = a.x[1] - q[1], dz = a.x[2] - q[2];
                        near[count] = j;
                        count += (dx * dx + dy * dy + dz * dz < support2) & (j != s);
                        if (count == kChunk) sum();
                    }
                }
            sum();
            const std::uint32_t i = mOwner[s];
            for (int c = 0; c < 3; ++c) mAcc[3 * i + c] = acc[c];
            mDrho[i] = drho;
        }
    });
}

double Solver::stableStep() const {
    double v2 = 0.0, a2 = 0.0;
    for (std::size_t i = 0; i < mN; ++i) {
        const double* v = &mVel[3 * i];
        const double* a = &mAcc[3 * i];
        v2 = std::max(v2, v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        a2 = std::max(a2, a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    }
    const double acoustic = mH / (mP.soundSpeed + std::sqrt(v2));
    const double force = std::sqrt(mH / std::sqrt(a2));
    return mP.courant * std::min(acoustic, force);
}

// Velocity Verlet; the rates at the new positions use velocity and density predicted with the
// old rates, because viscosity and continuity depend on them.
void Solver::step(double dt) {
    const double half = 0.5 * dt;
    mVelPredicted.resize(3 * mN);
    mRhoPredicted.resize(mN);
    for (std::size_t i = 0; i < mN; ++i) {
        for (int c = 0; c < 3; ++c) {
            const std::size_t k = 3 * i + c;
            mVel[k] += half * mAcc[k];
            mPos[k] += dt * mVel[k];
            // Crossing a wall swaps a particle with its mirror image, so reflecting it back
            // is invisible to the model; the thin layer sliding along the floor does it often.
            if (mPos[k] < 0.0 || mPos[k] > mTank[c]) {
                mPos[k] = mPos[k] < 0.0 ? -mPos[k] : 2.0 * mTank[c] - mPos[k];
                mVel[k] = -mVel[k];
                mAcc[k] = -mAcc[k];
            }
            mVelPredicted[k] = mVel[k] + half * mAcc[k];
        }
        mRho[i] += half * mDrho[i];
        mRhoPredicted[i] = mRho[i] + half * mDrho[i];
    }
    buildNeighbours(mPos, mVelPredicted, mRhoPredicted);
    computeRates();
    for (std::size_t k = 0; k < 3 * mN; ++k) mVel[k] += half * mAcc[k];
    for (std::size_t i = 0; i < mN; ++i) mRho[i] += half * mDrho[i];
}

void Solver::record(SphFrames& frames, std::size_t frame) const {
    frames.times[frame] = mP.frameTime(frame);
    float* x = frames.xyz.data() + 3 * frame * mN;
    float* v = frames.velocity.data() + 3 * frame * mN;
    for (std::size_t k = 0; k < 3 * mN; ++k) {
        x[k] = static_cast<float>(mPos[k]);
        v[k] = static_cast<float>(mVel[k]);
    }
}

SphFrames Solver::run() {
    SphFrames frames;
    frames.particles = mN;
    frames.times.resize(mP.frames);
    frames.xyz.resize(3 * mN * mP.frames);
    frames.velocity.resize(3 * mN * mP.frames);
    buildNeighbours(mPos, mVel, mRho);
    computeRates();
    record(frames, 0);
    double t = 0.0;
    for (std::size_t f = 1; f < mP.frames; ++f) {
        const double end = mP.frameTime(f);
        for (bool last = false; !last;) {
            double dt = stableStep();
            // Land exactly on the frame time without a sliver of a step before it.
            if (t + dt >= end) {
                dt = end - t;
                last = true;
            } else if (t + 2.0 * dt > end) {
                dt = 0.5 * (end - t);
            }
            step(dt);
            t = last ? end : t + dt;
        }
        record(frames, f);
    }
    return frames;
}

}  // namespace

SphFrames runSph(const SphParams& params) {
    return Solver(params).run();
}

}  // namespace plume::demo
