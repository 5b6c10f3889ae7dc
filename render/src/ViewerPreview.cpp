// SPDX-License-Identifier: MIT
#include "ViewerPreview.h"

#include <chrono>
#include <cstdio>

namespace plume::render {

ViewerPreview::~ViewerPreview() {
    if (mPending.valid()) mPending.wait();  // the provider holds references into the caller
}

std::shared_ptr<const cache::BakedStep> ViewerPreview::update(std::size_t step, bool waiting) {
    if (mPending.valid() &&
        mPending.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        mDoneStep = mPendingStep;
        mReady.reset();
        try {
            if (std::optional<cache::BakedStep> s = mPending.get())
                mReady = std::make_shared<const cache::BakedStep>(std::move(*s));
            mError.clear();
        } catch (const std::exception& e) {
            mError = "no preview of step " + std::to_string(mPendingStep) + ": " + e.what();
            std::fprintf(stderr, "warning: %s\n", mError.c_str());  // the exact step says more
        }
    }
    if (!waiting || !mProvider) return nullptr;
    if (mDoneStep == step) return mReady;
    if (!mPending.valid()) {  // the newest wanted step next; one on its way is let finish
        mPendingStep = step;
        mPending =
            std::async(std::launch::async, [provider = mProvider, step] { return provider(step); });
    }
    return nullptr;
}

}  // namespace plume::render
