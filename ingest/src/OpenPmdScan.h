// SPDX-License-Identifier: MIT
// Private to the openPMD reader: the root attributes, where iterations live, and what one
// iteration of a species holds (record components as datasets or constant records).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "Readers.h"
#include "Util.h"

namespace plume::ingest::openpmd {

/// The root group's attributes that say where things are.
struct Root {
    std::string version;  ///< "1.1.0"
    int major = 1;
    std::string encoding;         ///< groupBased, fileBased or variableBased (2.0)
    std::string basePath;         ///< "/data/%T/" ("/data/" for variableBased)
    std::string iterationFormat;  ///< fileBased: "data%T.h5"
    std::string particlesPath;    ///< "particles/"
    std::vector<std::pair<std::string, std::string>> about;  ///< author, software, date, ...
};
/// Throws IngestError for an unsupported version or encoding, or no particlesPath.
Root readRoot(hid_t file, const h5::Where& where);

/// An iteration's group inside a file.
struct IterationRef {
    std::uint64_t number = 0;
    std::string group;  ///< "/data/100/"
};
/// The iterations of a groupBased file in numeric order (variableBased: its one iteration).
std::vector<IterationRef> groupIterations(hid_t file, const Root& root, const h5::Where& where,
                                          util::WarningLog& log);
/// The iteration of a fileBased member; `number` is the one in its file name.
IterationRef memberIteration(hid_t file, const Root& root, std::optional<std::uint64_t> number,
                             const h5::Where& where, util::WarningLog& log);

/// A record component: a 1-D dataset, or a constant record (group with `value`, `shape`).
struct Component {
    std::string path;  ///< object path in the file
    bool constant = false;
    double value = 0.0;  ///< constant records
    double unitSI = 1.0;
    std::size_t rows = 0;
    ScalarType type = ScalarType::Float64;
};

/// The chosen species in one iteration.
struct Layout {
    std::string file;     ///< the file holding this iteration
    std::string species;  ///< the species group ("/data/100/particles/electrons")
    std::optional<Component> position[3], offset[3];  ///< absent axes are 0 (1D, 2D runs)
    std::optional<Component> id;
    std::vector<std::pair<AttributeInfo, std::vector<Component>>> attributes;
    bool float32 = false;  ///< float32 positions, unitSI 1, no offsets: read as stored
    bool problem = false;
};

/// Scans iterations for one species, chosen by name or (empty) the first one found.
class Scanner {
  public:
    Scanner(Root root, std::string requested, util::WarningLog& log);
    /// Fills `info` (count, time, attribute names) and `l`. Throws IngestError.
    void scanIteration(hid_t file, const IterationRef& ref, const h5::Where& where, StepInfo& info,
                       Layout& l);
    /// Throws when the requested species was in no iteration (listing those that were), or
    /// no species was found (with the first reason an iteration of `steps` cannot be read).
    void finish(const h5::Where& where, const std::vector<StepInfo>& steps) const;
    const std::string& species() const { return mSpecies; }
    const std::vector<AttributeInfo>& attributes() const { return mAttributes; }
    /// The layout's terms for `plume info`; `files` are the fileBased members.
    std::vector<std::pair<std::string, std::string>> properties(
        const std::vector<std::string>& files) const;

  private:
    Component component(hid_t file, const std::string& path, const h5::Where& where);
    void scanRecords(hid_t file, const std::vector<std::string>& names, const h5::Where& where,
                     StepInfo& info, Layout& l);

    Root mRoot;
    std::string mSpecies;
    std::vector<std::string> mAllSpecies;
    std::string mSpeciesCounts;  // "electrons (128), ions (64)" in the first iteration
    std::optional<Layout> mFirst;
    std::optional<double> mTimeUnitSI;
    std::vector<AttributeInfo> mAttributes;
    util::WarningLog& mLog;
};

/// Rows [first, first + n) of `c` in SI (value · unitSI) into `dst`, or added to it (`add`).
/// `dataset` is c.path opened (ignored for a constant record): readers open it once per step.
void readComponent(hid_t dataset, const Component& c, std::size_t first, std::size_t n, double* dst,
                   bool add, std::vector<char>& scratch, const h5::Where& where);
/// position + positionOffset of one axis in one pass: dst = position · unitSI + offset · unitSI,
/// the same two roundings as readComponent twice. For the common stored types (position
/// float32/float64, offset int32/int64/float32/float64, neither constant); false otherwise
/// (nothing read: use readComponent).
bool readPositionWithOffset(hid_t posDs, const Component& pos, hid_t offDs, const Component& off,
                            std::size_t first, std::size_t n, double* dst,
                            std::vector<char>& scratchPos, std::vector<char>& scratchOff,
                            const h5::Where& where);
/// All `count` rows of an attribute's components, interleaved, in SI.
void readAttribute(hid_t file, const std::vector<Component>& components, std::size_t count,
                   std::vector<float>& values, const h5::Where& where);

}  // namespace plume::ingest::openpmd
