// SPDX-License-Identifier: MIT
// plume: parses the command line, hands over to a subcommand, and turns every error into
// one clean message and a non-zero exit.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>

#include "Commands.h"
#include "MpiJob.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/Version.h"
#include "plume/cache/Allocator.h"

namespace plume::cli {

void DatasetFlags::add(CLI::App& command) {
    command.add_option("--positions", positions,
                       "Plain layout: a [T][N][3] dataset, or a group of [N][3] step datasets");
    command.add_option("--ids", ids, "Plain layout: particle ids ([T][N], [N] or a group)");
    command.add_option("--time", time, "Plain layout: a [T] dataset of step times");
    // One value per use (repeatable): unlimited values would swallow a FILE that follows.
    command
        .add_option("--attribute", attributes,
                    "Plain layout: NAME=PATH of a per-particle dataset (repeatable)")
        ->expected(1)
        ->allow_extra_args(false)
        ->take_all();
    command.add_option("--species", species,
                       "openPMD: the particle species to read (default: the first)");
    command.add_option("--group", group,
                       "H5MD: the particle group under /particles (default: the first)");
    command.add_option("--part-type", partType,
                       "GADGET/SWIFT snapshots: read PartType<K> (default: the first non-empty)");
    command.add_option("--max-read", maxRead,
                       "Refuse steps that decode to more than this (default: half the RAM, "
                       "or $PLUME_MAX_READ), e.g. 8GiB");
}

void printWarnings(const std::vector<std::string>& warnings) {
    for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

std::size_t byteSizeFlag(const std::string& flag, const std::string& text) {
    try {
        return plume::parseByteSize(text);
    } catch (const plume::Error& e) {
        throw plume::UsageError(flag + " '" + text + "': " + e.what());
    }
}

ingest::Query parseQueryFlag(const std::string& text) {
    try {
        return ingest::Query::parse(text);
    } catch (const ingest::QueryError& e) {
        throw plume::UsageError(std::string("--query: ") + e.what());
    }
}

ingest::OpenOptions DatasetFlags::options() const {
    ingest::OpenOptions o;
    if (!maxRead.empty()) o.maxReadBytes = byteSizeFlag("--max-read", maxRead);
    o.species = species;
    o.group = group;
    o.partType = partType;
    if (positions.empty()) {
        if (!ids.empty() || !time.empty() || !attributes.empty())
            throw plume::UsageError(
                "--ids, --time and --attribute belong to the plain layout: "
                "name the positions with --positions too");
        return o;
    }
    ingest::PlainLayout plain{positions, ids, time, {}};
    for (const std::string& a : attributes) {
        const auto eq = a.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == a.size())
            throw plume::UsageError("--attribute wants NAME=PATH, got '" + a + "'");
        plain.attributes.emplace_back(a.substr(0, eq), a.substr(eq + 1));
    }
    o.plain = std::move(plain);
    return o;
}

ErrorMessage describeError(std::exception_ptr error) {
    try {
        std::rethrow_exception(error);
    } catch (const plume::UsageError& e) {
        return {2, std::string("plume: error: ") + e.what() +
                       "\nRun with --help for more information.\n"};
    } catch (const plume::Error& e) {
        return {1, std::string("plume: error: ") + e.what() + "\n"};
    } catch (const std::filesystem::filesystem_error& e) {
        // A path the user gave (an output folder, a cache folder) that cannot be made or read.
        std::string paths = e.path1().string();
        if (!e.path2().empty()) paths += " -> " + e.path2().string();
        return {1, "plume: error: " + paths + ": " + e.code().message() + "\n"};
    } catch (const std::bad_alloc&) {
        return {1,
                "plume: error: out of memory: the input needs more than this machine gives "
                "(--max-read bounds a step's read, --max-grid or --memory a grid)\n"};
    } catch (const std::exception& e) {
        return {70, std::string("plume: internal error: ") + e.what() + "\n"};
    } catch (...) {
        return {70, "plume: internal error: an unknown exception\n"};
    }
}

}  // namespace plume::cli

int main(int argc, char** argv) {
    plume::cache::tuneAllocatorForStreaming();  // before any thread: steps reuse freed memory
    CLI::App app{"Plume: out-of-core streaming viewer for particle simulation time series"};
    app.set_version_flag("--version", plume::versionString());
    app.require_subcommand(1);
    int exitCode = 0;
    plume::cli::addInfoCommand(app, exitCode);
    plume::cli::addDemoCommand(app, exitCode);
    plume::cli::addBakeCommand(app, exitCode);
    plume::cli::addRenderCommand(app, exitCode);
    plume::cli::addViewCommand(app, exitCode);
    plume::cli::addPlayCommand(app, exitCode);
    plume::cli::addCacheCommand(app, exitCode);
    // Exit status (docs/CLI.md): 0 ok; 1 a problem in the data, or a value that does not fit
    // it; 2 a malformed command line; 70 a bug.
    try {
        // CLI11 says only "A subcommand is required" for a misspelt one.
        if (argc > 1 && argv[1][0] != '-') {
            std::string known;
            bool found = false;
            for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
                found = found || sub->get_name() == argv[1],
                known += (known.empty() ? "" : ", ") + sub->get_name();
            if (!found)
                throw plume::UsageError("unknown command '" + std::string(argv[1]) + "' (" + known +
                                        ")");
        }
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // CLI11's own codes (105-109) say which parse error it was; ours say that it was one.
        // --help and --version are "errors" of code 0. Under an MPI launcher rank 0 alone says it.
        if (plume::cli::launcherFromEnvironment().rank > 0) return e.get_exit_code() == 0 ? 0 : 2;
        return app.exit(e) == 0 ? 0 : 2;
    } catch (...) {
        const plume::cli::ErrorMessage m = plume::cli::describeError(std::current_exception());
        std::fputs(m.text.c_str(), stderr);
        return m.code;
    }
    return exitCode;
}
