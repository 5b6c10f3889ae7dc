// SPDX-License-Identifier: MIT
// The plume subcommands. Each registers itself on the app and sets `exitCode` when it runs.
#pragma once
#include <CLI/CLI.hpp>

#include <exception>
#include <string>

#include "plume/ingest/Dataset.h"
#include "plume/ingest/Query.h"

namespace plume::cli {

/// Flags every command that opens a dataset shares: the plain layout, the selections within
/// a layout (openPMD species, H5MD particle group, PartType k) and the read cap.
struct DatasetFlags {
    std::string positions, ids, time;
    std::vector<std::string> attributes;  // NAME=PATH
    std::string species, group;
    std::optional<int> partType;
    std::string maxRead;

    void add(CLI::App& command);
    /// Throws plume::Error for a malformed --attribute or --max-read.
    ingest::OpenOptions options() const;
};

/// plume::parseByteSize for the value of `flag`; throws plume::UsageError naming the flag.
std::size_t byteSizeFlag(const std::string& flag, const std::string& text);

/// ingest::Query::parse for --query; a syntax error becomes a plume::UsageError.
ingest::Query parseQueryFlag(const std::string& text);

/// What main() says for an error escaping a command, and its exit status (docs/CLI.md): 1 a
/// problem in the data, 2 a malformed command line, 70 a bug. `text` ends in a newline.
struct ErrorMessage {
    int code = 0;
    std::string text;
};
ErrorMessage describeError(std::exception_ptr error);

/// Every command's warnings: one stream (stderr) and one style ("warning: TEXT").
void printWarnings(const std::vector<std::string>& warnings);

void addInfoCommand(CLI::App& app, int& exitCode);
void addDemoCommand(CLI::App& app, int& exitCode);
void addBakeCommand(CLI::App& app, int& exitCode);
void addRenderCommand(CLI::App& app, int& exitCode);
void addViewCommand(CLI::App& app, int& exitCode);
void addPlayCommand(CLI::App& app, int& exitCode);
void addCacheCommand(CLI::App& app, int& exitCode);

}  // namespace plume::cli
