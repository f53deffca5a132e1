// iface convert DIR... -o OUTDIR: whole trees of VRML files to glTF, each file in its own process
// (a file that crashes the converter fails alone), resumable, and sliceable into shards.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace iface::cli {

struct BatchOptions {
  std::vector<std::string> inputs;     // directories (walked) and single files
  std::string out_dir;
  int jobs = 1;                        // conversions at once. Unit: processes.
  std::size_t shard = 0, shards = 1;   // convert only the files whose slice is `shard` of `shards`
  std::string report;                  // JSON-lines report; "" for OUTDIR/report.jsonl
  std::vector<std::string> pass_args;  // options passed on to each file's conversion
  bool force = false;                  // convert even when the output is newer than the input
};

// One input file of a batch: where it is and where its .glb goes (relative to OUTDIR).
struct BatchFile {
  std::string input;
  std::string rel_output;
};

// The files a batch converts, sorted by output path: every .wrl, .wrl.gz and .wrz below each
// directory (symbolic links followed), each mirrored under OUTDIR (below the directory's own name
// when several directories are given), and single files by their name.
std::vector<BatchFile> collectBatchFiles(const std::vector<std::string>& inputs, std::string& error);

// The slice a file belongs to: a hash (FNV-1a, 64 bits) of its relative output path modulo the
// number of shards. It depends only on the path, so slices are the same on every machine and do
// not move when other files come or go.
std::size_t shardOf(const std::string& rel_output, std::size_t shards);

// Runs the batch; returns the exit status (1 when any file failed).
// A JSON string literal of `s` (quotes, backslashes and control characters escaped): the
// conversion reports, one file's and the batch's.
std::string jsonString(const std::string& s);

int runConvertBatch(const BatchOptions& o);

}  // namespace iface::cli
