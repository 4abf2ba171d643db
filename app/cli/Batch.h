// clearview-render --batch LIST.tsv: many studies, one job a line (docs/CLI.md, Many
// studies). Each job runs as a child process of the same executable under a time limit, so a job
// that fails, crashes or hangs is reported and the others go on; a job whose output exists is
// skipped (outputs appear only complete: core/AtomicFile.h), so a run interrupted and started
// again does only what is left. A part K/N of the list (a Slurm job array's task) renders every
// N-th job; scripts/slurm-batch.sh submits the parts and gathers their summaries.
#pragma once

#include <string>
#include <vector>

namespace clearview::app {

// One line of the list. Paths are absolute: relative ones are resolved against the list file's
// folder (not the working directory), so a list moves with its studies.
struct BatchJob {
    int line = 0;         // 1-based line number in the list file
    std::string input;    // a DICOM folder (--dicom) or a volume file (--volume)
    std::string output;   // the PNG
    std::string session;  // optional: its settings override the command line's for this job
    // Why the job cannot run, found when the list was read: a path of the line that cannot be
    // checked (a name too long, a loop of symbolic links, a folder one may not search). The job
    // fails alone with it; the others run.
    std::string problem;
};

// Reads LIST.tsv: `INPUT<TAB>OUT.png[<TAB>SESSION.json]` a line; empty lines and lines starting
// with '#' are skipped. Throws InputError naming the file and line for a list that cannot be read,
// a line without two or three non-empty columns, an output named twice, an output that exists and
// is no regular file (a device such as /dev/full or /dev/null, a folder, a pipe), or an output
// that is read by the batch (the list itself, a job's input or session, a data file a volume
// header names, or a file inside a DICOM folder of the list; by path and by identity, so a link
// counts). A path that cannot be checked is no reason to refuse the list: its job gets a problem.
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
// the signal after printing the summary so far, with "interrupted": true. The summary says what
// is on disk: a job stopped (by the batch's end or its time limit) after its image was placed is
// rendered, as a run started again would find it.
int runBatch(const BatchOptions& options);

}  // namespace clearview::app
