// `shaderconf ci`: one command for a CI job, doing what a workflow did in five steps (affected,
// gate, comment, JUnit, results, history, dashboard) and writing every output into one folder,
// whatever the verdict. This is the job's logic that needs no device: which revision the
// change is judged since, which functions a change of the committed baseline selects, where
// the outputs go and what the job's own record of itself says. The run and the gate are
// tools/gate.cpp's (gate_results), which `gate` calls too, so that both judge alike.
//
// The cases a CI job meets, and what it does:
//   - a pull/merge request: the functions its commits affect since the merge-base with its
//     target branch (origin/<target>, from the CI's environment: harness/report/ci_env.h),
//     judged against the committed baseline; only committed changes count, since the
//     job's workspace also holds the tool's checkout and the outputs, which no commit has;
//   - a change of the baseline directory alone: the functions whose baseline records it
//     changed (or all of a baseline file it adds, or whose slack it changes) are run and gated
//     against the new baseline, so that a baseline edited by hand cannot pass unjudged;
//   - a change of stage files alone (*.frag, *.rgen, ...): the library never reads them, so
//     nothing is affected; the gate passes saying so, and every output is still written (the
//     sticky comment and the test report of an earlier push are replaced), --untested still
//     reads the library;
//   - a push (no target branch): every function, which gives the target branch's trend;
//   - no history yet: it is created, and the dashboard is written from whatever it holds (one
//     run after a first job that ran something, none after one that ran nothing);
//   - a fork's pull request, whose token cannot write: nothing here needs one. The comment is
//     a file (and the job summary where GITHUB_STEP_SUMMARY is set), posted by a later job
//     that has the rights (examples/ci/).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/report/ci_env.h"

namespace sc {

// The files of one job, all under `dir`.
struct CiOutputs {
  std::filesystem::path dir, comment, junit, results, dashboard, job, history;
};
// comment.md, junit.xml, results.json, dashboard/ (index.html), ci.json; the history is
// `history` where given (a cache or a branch keeps it between jobs), else dir/history.sqlite.
CiOutputs ci_outputs(const std::filesystem::path& dir, const std::filesystem::path& history = {});

// The revision the change is judged since: `option` where given; else, in a pull/merge
// request, its target branch as the remote-tracking ref origin/<target> where git knows it,
// else <target> itself; "" (every function) for a push or outside CI. Throws sc::Error when
// the target is a branch git does not know (a shallow clone, or the target not fetched),
// with what to fetch.
std::string ci_since(const std::string& option, const CiEnvironment& ci, const std::filesystem::path& library_root);

// The functions a change of the baseline selects, with the reasons, one line a function (or
// a file).
struct BaselineChange {
  std::vector<std::string> ids;
  std::vector<std::string> reasons;
};
// Between two documents of one baseline file (null `before`: the file is new, so every
// function it lists): each function whose record differs, is added or is removed; every
// function of either when the slack or the driver changed, which re-judges them all.
// Records are compared as the documents have them, every field, not through the typed model
// (results_model.h) the gate reads: a field the model does not read (yet) still counts as a
// change here, so the selection can only grow. It decides what is re-judged, never a verdict.
BaselineChange baseline_changes(const nlohmann::json& before, const nlohmann::json& after, const std::string& file);
// The baseline directory (or file) `baseline` now against the same path in `old_library_root`'s
// tree (the merge-base's, harness/report/affected.h RevisionTree), both placed by their path
// relative to `library_root`. A file that is not valid JSON on either side is left to the
// gate, which reads and refuses it.
BaselineChange baseline_changes_since(const std::filesystem::path& baseline, const std::filesystem::path& library_root,
                                      const std::filesystem::path& old_library_root);

// The results as the job records them: a detached checkout (a pull request's, where git says
// the branch is "HEAD") gets the CI's branch name, so that the history and the dashboard
// file the run under the pull request's branch and not as the latest of nothing.
void stamp_ci_origin(nlohmann::json& results, const CiEnvironment& ci);

// ci.json: what the job decided and produced, for the steps and jobs after it (the one that
// posts the comment reads the pull request's number from it: a workflow_run job is not told).
// `exit_code` is the gate's verdict, which the JUnit and the comment state too.
nlohmann::json ci_job_record(const CiEnvironment& ci, const std::string& since, const CiOutputs& out, int exit_code,
                             size_t worse, bool nothing_affected, const std::vector<std::string>& affected,
                             const std::string& dashboard_url);

// A job that could not judge the change (exit 2: a usage or environment error, such as a
// target branch that was not fetched): a comment and a JUnit report that say so with the
// message, so that neither an earlier push's comment stands nor a reader sees green.
std::string ci_error_markdown(const std::string& message);
std::string ci_error_junit(const std::string& message, const std::string& timestamp);

}  // namespace sc
