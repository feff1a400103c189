// routepref-mpi: `routepref train` over MPI processes (mpi/distributed.hpp), run as
//   mpirun -np N routepref-mpi train --net NET --db DB --model NAME [...]
// with the options of `routepref train` and the same model, to the bit, for any N. A separate
// binary so that routepref does not link MPI. The first process prints the model and saves
// it; a process that fails ends the whole job (MPI_Abort) before anything is saved.
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <streambuf>
#include <vector>

#include "mpi/distributed.hpp"
#include "pipeline/network.hpp"
#include "pipeline/steps.hpp"
#include "store/database.hpp"
#include "tools/cli.hpp"

namespace {

// Where the other processes' progress goes: nowhere. It puts std::cerr's buffer back when it
// goes, on every way out of main: std::cerr outlives main, and flushing a buffer gone with
// main's frame at exit crashed every process but the first after a wrong option.
class SilencedCerr : std::streambuf {
  public:
    explicit SilencedCerr(bool silence) : m_saved(silence ? std::cerr.rdbuf(this) : nullptr) {}
    ~SilencedCerr() override { restore(); }
    SilencedCerr(const SilencedCerr&) = delete;
    SilencedCerr& operator=(const SilencedCerr&) = delete;
    void restore() {
        if (m_saved) std::cerr.rdbuf(m_saved);
        m_saved = nullptr;
    }

  private:
    int overflow(int c) override { return c; }
    std::streambuf* m_saved;
};

int train(const routepref::tools::TrainArgs& a) {
    using namespace routepref;
    const int rank = mpi::world_rank();
    // the other learners run in one process: every process would do all of the work
    if (a.settings.learner != "maxent")
        throw std::runtime_error("routepref-mpi trains MaxEnt only; train --learner " +
                                 a.settings.learner + " with routepref");
    const auto net = pipeline::load_network(a.network.net, a.network.vclass);
    // the first process opens (and, where needed, migrates) the store before the others read
    std::unique_ptr<store::Database> db;
    if (rank == 0) db = std::make_unique<store::Database>(a.db);
    MPI_Barrier(MPI_COMM_WORLD);
    if (rank != 0) db = std::make_unique<store::Database>(a.db);
    pipeline::TrainRun run;
    auto evaluator = std::make_shared<mpi::DistributedEvaluator>(MPI_COMM_WORLD);
    run.evaluator = [evaluator](const maxent::Likelihood& l, const Eigen::VectorXd& t, int n) {
        return (*evaluator)(l, t, n);
    };
    run.team = &evaluator->team();
    run.save = rank == 0;
    run.progress = rank == 0 ? &std::cerr : nullptr;
    const auto report = pipeline::train_into(*db, net, a.settings, run);
    // the first process closes the store last, alone: the last connection to close folds the
    // write-ahead log into the database and removes it, which two closing at once both skip
    // (each still sees the other), leaving the saved model in the -wal file beside it
    if (rank != 0) db.reset();
    MPI_Barrier(MPI_COMM_WORLD);
    if (rank == 0) db.reset();
    // each process's peak memory (its resident set's), in rank order
    const double peak = pipeline::peak_rss_mb();
    std::vector<double> peaks(static_cast<std::size_t>(mpi::world_size()));
    MPI_Gather(&peak, 1, MPI_DOUBLE, peaks.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (rank == 0) {
        auto out = tools::model_json(report.model);
        out["processes"] = mpi::world_size();
        out["bytes_received_per_process"] = evaluator->bytes_received();
        // the run's every evaluation: each λ's fit and validation, the standard errors'
        out["evaluations_in_run"] = evaluator->evaluations();
        out["peak_rss_mb_per_process"] = peaks;
        // how the shares were exchanged (mpi/distributed.hpp)
        out["exchange"] = evaluator->team().in_shared_memory() ? "shared memory" : "messages";
        out["train_trips_read_per_process"] = report.trips_read_by_process;
        std::cout << out.dump(2) << "\n";
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    routepref::tools::tune_malloc(argv);
    // with --threads above 1, whichever thread finishes a block takes the next from the
    // processes' queue (one thread at a time)
    int provided = MPI_THREAD_SINGLE;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
    const int rank = routepref::mpi::world_rank();
    if (provided < MPI_THREAD_SERIALIZED) {
        if (rank == 0)
            std::fprintf(stderr,
                         "routepref-mpi: this MPI cannot be called from several threads "
                         "one at a time (MPI_THREAD_SERIALIZED)\n");
        MPI_Finalize();
        return 1;
    }
    SilencedCerr silenced(rank != 0);  // loading messages: once, from the first
    CLI::App app{"routepref-mpi: routepref train over MPI processes (mpirun -np N ...)"};
    app.set_version_flag("--version", "routepref-mpi " ROUTEPREF_VERSION);
    app.require_subcommand(1);
    routepref::tools::TrainArgs args;
    auto* c = app.add_subcommand("train", "Learn feature weights from the stored trips, over MPI");
    routepref::tools::add_train_options(c, args);
    int rc = 0;
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        std::ostream quiet(nullptr);  // --help, --version and usage errors: once, from the first
        rc = rank == 0 ? app.exit(e) : app.exit(e, quiet, quiet);
        MPI_Finalize();
        return rc;
    }
    try {
        rc = train(args);
    } catch (const std::exception& e) {
        silenced.restore();
        std::fprintf(stderr, "routepref-mpi: process %d of %d: %s\n", rank,
                     routepref::mpi::world_size(), e.what());
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    MPI_Finalize();
    return rc;
}
