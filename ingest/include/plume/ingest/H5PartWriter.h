// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

namespace plume::ingest {

/// Writes an H5Part file (demo sequences, benchmark inputs, test fixtures). The file is
/// written under a temporary name beside `path` and renamed by commit(), so a crash or an
/// exception never leaves a half-written file at `path`.
class H5PartWriter {
  public:
    /// A per-particle field: `components` interleaved values per particle. Fields with more
    /// than one component are stored as `name_0`, `name_1`, ... (the H5Part convention).
    struct Field {
        std::string name;
        int components = 1;
        std::span<const float> values;
    };

    /// Throws IngestError when the temporary file cannot be created.
    explicit H5PartWriter(std::filesystem::path path);
    ~H5PartWriter();
    H5PartWriter(const H5PartWriter&) = delete;
    H5PartWriter& operator=(const H5PartWriter&) = delete;

    void setFileAttribute(const std::string& name, double value);
    void setFileAttribute(const std::string& name, const std::string& value);

    /// Writes group `Step#<stepNumber>` with x, y, z (float32), `id` (int64, when not empty),
    /// each field, and the `TimeValue` attribute.
    void writeStep(std::size_t stepNumber, double time, std::span<const float> xyz,
                   std::span<const std::int64_t> ids, std::span<const Field> fields = {});
    /// Same with float64 coordinates.
    void writeStep(std::size_t stepNumber, double time, std::span<const double> xyz,
                   std::span<const std::int64_t> ids, std::span<const Field> fields = {});

    /// Datasets created from now on are chunked, `rows` rows per chunk (0: contiguous, the
    /// default). Large simulation codes write either; readers must be fast on both.
    void setChunkRows(std::size_t rows);

    /// One column of a step written piece by piece (beginStep/writeRows): float32, or int64.
    struct Column {
        std::string name;
        bool int64 = false;
    };
    /// Creates group `Step#<stepNumber>` with `TimeValue` and one dataset of `rows` rows per
    /// column, to be filled by writeRows in any order, so that a step of 1e8 particles needs
    /// no 1e8-row buffer. Ends the step begun before, if any.
    void beginStep(std::size_t stepNumber, double time, std::size_t rows,
                   std::span<const Column> columns);
    /// Writes rows [first, first + values.size()) of column `column` of the step begun last.
    /// Throws IngestError for a column of the other type, or rows beyond the step.
    void writeRows(std::size_t column, std::size_t first, std::span<const float> values);
    void writeRows(std::size_t column, std::size_t first, std::span<const std::int64_t> values);

    /// Flushes, closes and renames onto `path`. Throws IngestError.
    void commit();

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace plume::ingest
