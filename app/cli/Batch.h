// clearview-render --batch LIST.tsv: many studies, one job a line (../shared/CLI.md, "Many
// studies"). Each job runs as a child process of the same executable under a time limit, so a job
// that fails, crashes or hangs is reported and the others go on; a job whose output exists is
// skipped (outputs appear only complete: io/data/AtomicFile.h), so a run interrupted and started
// again does only what is left. A part K/N of the list (a Slurm job array's task) renders every
// N-th job; scripts/slurm-batch.sh submits the parts and gathers their summaries.
#pragma once

#include <string>
#include <vector>

namespace cv::app {

// One line of the list. Paths are absolute: relative ones are resolved against the list file's
// folder (not the working directory), so a list moves with its studies.
struct BatchJob {
    int line = 0;         // 1-based line number in the list file
    std::string input;    // a DICOM folder (--dicom) or a volume file (--volume)
    std::string output;   // the PNG
    std::string session;  // optional: its settings override the command line's for this job
};

// Reads LIST.tsv: `INPUT<TAB>OUT.png[<TAB>SESSION.json]` a line; empty lines and lines starting
// with '#' are skipped. Throws InputError naming the file and line for a list that cannot be read,
// a line without two or three non-empty columns, an output named twice, or an output that is an
// input of the list (a job's input or session, or inside a DICOM folder of the list).
std::vector<BatchJob> readBatchList(const std::string& listFile);

// The jobs of part `part` of `parts` (1-based): every parts-th job of the list, starting with
// the part-th, so that slow and fast studies spread over the parts.
std::vector<BatchJob> batchPart(const std::vector<BatchJob>& jobs, int part, int parts);

struct BatchOptions {
    std::string listFile;
    int part = 1, parts = 1;           // --batch-part K/N (or "slurm": from the array task)
    double jobTimeoutSeconds = 900;    // --job-timeout S: a job running longer is stopped
    int parallel = 1;                  // --batch-parallel N: jobs run at once
    bool force = false;                // --force: render jobs whose output exists again
    std::vector<std::string> jobArgs;  // the other options, given to every job
};

// --batch-part slurm: part and parts of this Slurm array task (SLURM_ARRAY_TASK_ID, _MIN, _STEP,
// _COUNT). Throws UsageError outside an array task.
std::pair<int, int> slurmArrayPart();

// Runs the jobs of the part, prints one JSON object on stdout:
// {list, part, jobs, ok, skipped, failed: [{line, input, error}], rendered: [{line, input,
// output, seconds, cpu_seconds}], seconds, cpu_seconds} (ok counts skipped jobs: their output is
// there), progress on stderr. Returns 0 when every job succeeded, 3 when any failed. SIGINT,
// SIGTERM and SIGHUP stop the running jobs (they leave no partial output) and end the batch with
// the signal after printing the summary so far, with "interrupted": true.
int runBatch(const BatchOptions& options);

}  // namespace cv::app
