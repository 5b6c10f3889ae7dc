// SPDX-License-Identifier: MIT
// MpiJob over MPI: the only file of Plume that includes mpi.h. The work queue is served by
// rank 0 from a thread of its own (MPI_THREAD_SERIALIZED: that thread alone calls MPI while the
// queue runs), so rank 0 bakes too and a rank asking for work is answered within about a
// millisecond however long rank 0's own step takes. Every wait polls with short sleeps instead
// of MPI's busy polling: ranks that share a node's cores must not spin while others bake.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "MpiJob.h"
#include "plume/Error.h"

namespace plume::cli {

bool mpiBuilt() noexcept {
    return true;
}

namespace {

constexpr int kTagAsk = 71;   // worker -> rank 0: busy seconds, then the last result (if any)
constexpr int kTagItem = 72;  // rank 0 -> worker: the next item, or -1 when the queue is empty

/// Sleeps a little longer each time nothing happened (20 us up to 1 ms); reset() after news.
class Backoff {
  public:
    void pause() {
        if (mSpins < 64) {
            ++mSpins;
            std::this_thread::yield();
            return;
        }
        std::this_thread::sleep_for(mSleep);
        mSleep = std::min(mSleep * 2, std::chrono::microseconds(1000));
    }
    void reset() { mSpins = 0, mSleep = std::chrono::microseconds(20); }

  private:
    int mSpins = 0;
    std::chrono::microseconds mSleep{20};
};

void check(int rc, const char* call) {
    if (rc != MPI_SUCCESS)
        throw plume::Error(std::string("MPI: ") + call + " failed (code " + std::to_string(rc) +
                           ")");
}

void waitFor(MPI_Request& request) {
    Backoff backoff;
    for (int done = 0;;) {
        check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "MPI_Test");
        if (done) return;
        backoff.pause();
    }
}

class Job final : public MpiJob {
  public:
    Job() {
        int initialised = 0;
        MPI_Initialized(&initialised);
        if (!initialised)
            check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &mProvided),
                  "MPI_Init_thread");
        else
            MPI_Query_thread(&mProvided);
        MPI_Comm_rank(MPI_COMM_WORLD, &mRank);
        MPI_Comm_size(MPI_COMM_WORLD, &mSize);
        MPI_Comm node;
        check(
            MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, mRank, MPI_INFO_NULL, &node),
            "MPI_Comm_split_type");
        int nodeRank = 0;
        MPI_Comm_size(node, &mNodeRanks);
        MPI_Comm_rank(node, &nodeRank);
        MPI_Comm_free(&node);
        // A measuring switch (docs/BENCHMARKS.md, "Cluster bake"): rank 0 serves the queue only.
        const char* servesOnly = std::getenv("PLUME_MPI_ROOT_SERVES_ONLY");
        mRootServesOnly = servesOnly && *servesOnly && std::string(servesOnly) != "0";
        int leader = nodeRank == 0 ? 1 : 0;
        check(MPI_Allreduce(&leader, &mNodes, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD),
              "MPI_Allreduce");
    }
    ~Job() override {
        int finalised = 0;
        MPI_Finalized(&finalised);
        if (!finalised) MPI_Finalize();
    }

    int rank() const override { return mRank; }
    int size() const override { return mSize; }
    int nodeRanks() const override { return mNodeRanks; }
    int nodes() const override { return mNodes; }
    bool rootWorks() const override {
        return mSize == 1 || (mProvided >= MPI_THREAD_SERIALIZED && !mRootServesOnly);
    }

    void barrier() override {
        MPI_Request r;
        check(MPI_Ibarrier(MPI_COMM_WORLD, &r), "MPI_Ibarrier");
        waitFor(r);
    }

    std::string broadcast(const std::string& text) override {
        std::uint64_t n = text.size();
        MPI_Request r;
        check(MPI_Ibcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD, &r), "MPI_Ibcast");
        waitFor(r);
        std::string out = mRank == 0 ? text : std::string(n, '\0');
        check(MPI_Ibcast(out.data(), int(n), MPI_BYTE, 0, MPI_COMM_WORLD, &r), "MPI_Ibcast");
        waitFor(r);
        return out;
    }

    std::vector<std::string> gather(const std::string& text) override {
        int n = int(text.size());
        std::vector<int> counts(mRank == 0 ? mSize : 0), offsets(counts.size());
        MPI_Request r;
        check(MPI_Igather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD, &r),
              "MPI_Igather");
        waitFor(r);
        std::string all;
        if (mRank == 0) {
            int total = 0;
            for (int i = 0; i < mSize; ++i) offsets[i] = total, total += counts[i];
            all.resize(std::size_t(total));
        }
        check(MPI_Igatherv(text.data(), n, MPI_BYTE, all.data(), counts.data(), offsets.data(),
                           MPI_BYTE, 0, MPI_COMM_WORLD, &r),
              "MPI_Igatherv");
        waitFor(r);
        std::vector<std::string> out;
        for (std::size_t i = 0; i < counts.size(); ++i)
            out.push_back(all.substr(std::size_t(offsets[i]), std::size_t(counts[i])));
        return out;
    }

    int maxOver(int value) override {
        int out = value;
        MPI_Request r;
        check(MPI_Iallreduce(&value, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD, &r),
              "MPI_Iallreduce");
        waitFor(r);
        return out;
    }

    std::vector<double> distribute(const std::vector<std::size_t>& items, const Work& work,
                                   const Report& report) override {
        if (mRank != 0) return askForWork(work), std::vector<double>{};
        std::vector<double> busy(std::size_t(mSize), 0.0);
        std::mutex queueMutex, reportMutex;
        std::size_t next = 0;
        auto take = [&]() -> std::optional<std::size_t> {
            std::lock_guard lock(queueMutex);
            if (next == items.size()) return std::nullopt;
            return items[next++];
        };
        auto deliver = [&](int from, const std::string& result) {
            std::lock_guard lock(reportMutex);
            report(from, result);
        };
        auto workHere = [&] {
            while (const auto item = take()) {
                const auto t0 = std::chrono::steady_clock::now();
                const std::string result = work(*item);
                busy[0] +=
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                deliver(0, result);
            }
        };
        if (mSize == 1) {
            workHere();
            return busy;
        }
        auto serve = [&] { serveQueue(take, deliver, busy); };
        if (rootWorks()) {
            std::thread server(serve);
            workHere();
            server.join();
        } else {
            serve();  // MPI gave no thread support: rank 0 serves only
        }
        return busy;
    }

  private:
    int mProvided = MPI_THREAD_SINGLE, mRank = 0, mSize = 1, mNodeRanks = 1, mNodes = 1;
    bool mRootServesOnly = false;

    template <class Take, class Deliver>
    void serveQueue(Take& take, Deliver& deliver, std::vector<double>& busy) {
        int active = mSize - 1;
        std::vector<long long> replies(std::size_t(mSize), -1);
        std::vector<MPI_Request> sends(std::size_t(mSize), MPI_REQUEST_NULL);
        Backoff backoff;
        while (active > 0) {
            int flag = 0;
            MPI_Status status;
            check(MPI_Iprobe(MPI_ANY_SOURCE, kTagAsk, MPI_COMM_WORLD, &flag, &status),
                  "MPI_Iprobe");
            if (!flag) {
                backoff.pause();
                continue;
            }
            backoff.reset();
            int n = 0;
            MPI_Get_count(&status, MPI_BYTE, &n);
            const int from = status.MPI_SOURCE;
            std::string message(std::size_t(n), '\0');
            check(MPI_Recv(message.data(), n, MPI_BYTE, from, kTagAsk, MPI_COMM_WORLD,
                           MPI_STATUS_IGNORE),
                  "MPI_Recv");
            if (message.size() < sizeof(double) + 1)
                throw plume::Error("MPI: a malformed request from rank " + std::to_string(from));
            std::memcpy(&busy[std::size_t(from)], message.data(), sizeof(double));
            if (message[sizeof(double)] == 'R') deliver(from, message.substr(sizeof(double) + 1));
            const std::optional<std::size_t> item = take();
            check(MPI_Wait(&sends[std::size_t(from)], MPI_STATUS_IGNORE), "MPI_Wait");
            replies[std::size_t(from)] = item ? static_cast<long long>(*item) : -1;
            check(MPI_Isend(&replies[std::size_t(from)], 1, MPI_LONG_LONG, from, kTagItem,
                            MPI_COMM_WORLD, &sends[std::size_t(from)]),
                  "MPI_Isend");
            if (!item) --active;
        }
        check(MPI_Waitall(mSize, sends.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
    }

    void askForWork(const Work& work) {
        double busy = 0;
        std::string result;
        bool have = false;
        for (;;) {
            std::string ask(sizeof(double), '\0');
            std::memcpy(ask.data(), &busy, sizeof(double));
            ask += have ? 'R' : 'F';
            ask += result;
            MPI_Request r;
            check(MPI_Isend(ask.data(), int(ask.size()), MPI_BYTE, 0, kTagAsk, MPI_COMM_WORLD, &r),
                  "MPI_Isend");
            waitFor(r);
            long long item = -1;
            check(MPI_Irecv(&item, 1, MPI_LONG_LONG, 0, kTagItem, MPI_COMM_WORLD, &r), "MPI_Irecv");
            waitFor(r);
            if (item < 0) return;
            const auto t0 = std::chrono::steady_clock::now();
            result = work(std::size_t(item));
            busy += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            have = true;
        }
    }
};

}  // namespace

std::unique_ptr<MpiJob> MpiJob::start() {
    return std::make_unique<Job>();
}

}  // namespace plume::cli
