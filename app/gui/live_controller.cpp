#include "live_controller.hpp"

#include <QThread>
#include <chrono>
#include <exception>
#include <utility>

namespace decotune::gui {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

struct LiveController::Job {
  std::uint64_t generation{0};
  workbench::Request request;
  std::optional<workbench::Request> reference;
  std::shared_ptr<std::atomic<bool>> cancel;
};

/// The compared set's last results: the reference changes far less often than the current set,
/// so it is computed again only when its request changes. Touched on the worker thread only.
struct LiveController::Worker {
  std::optional<workbench::Request> request;
  std::shared_ptr<const workbench::LiveResult> live;
  std::shared_ptr<const workbench::ExtendedResult> extended;
  /// Rules of channels an edit did not touch are kept from the last computation.
  workbench::RuleCache rules;

  void run(const Job& job, LiveController* controller) {
    auto post = [controller](auto f) {
      QMetaObject::invokeMethod(controller, std::move(f), Qt::QueuedConnection);
    };
    const auto start = std::chrono::steady_clock::now();
    LiveUpdate live_update;
    live_update.generation = job.generation;
    live_update.request = job.request;
    try {
      live_update.live = std::make_shared<const workbench::LiveResult>(
          workbench::compute_live(job.request, &rules));
    } catch (const std::exception& e) {
      FailedUpdate failed{job.generation, QString::fromStdString(e.what()), std::nullopt};
      try {
        failed.check = analysis::check(job.request.estimators, job.request.tolerances,
                                       analysis::rule_context(job.request.scenario));
      } catch (const std::exception&) {
        // The message above says why nothing could be computed.
      }
      post([controller, failed = std::move(failed)]() mutable {
        controller->on_failed(std::move(failed));
        controller->on_job_done();
      });
      return;
    }
    if (job.reference) {
      if (!request || *request != *job.reference) {
        request.reset();
        extended.reset();
        try {
          live = std::make_shared<const workbench::LiveResult>(
              workbench::compute_live(*job.reference, &rules));
          request = job.reference;
        } catch (const std::exception& e) {
          live.reset();
          live_update.reference_error = QString::fromStdString(e.what());
        }
      }
      live_update.reference = live;
    }
    live_update.seconds = seconds_since(start);
    post([controller, u = std::move(live_update)]() mutable { controller->on_live(std::move(u)); });

    const auto extended_start = std::chrono::steady_clock::now();
    ExtendedUpdate extended_update;
    extended_update.generation = job.generation;
    try {
      if (auto e = workbench::compute_extended(job.request, job.cancel.get())) {
        extended_update.extended = std::make_shared<const workbench::ExtendedResult>(*std::move(e));
      }
      if (extended_update.extended && job.reference && request) {
        if (!extended) {
          if (auto e = workbench::compute_extended(*job.reference, job.cancel.get())) {
            extended = std::make_shared<const workbench::ExtendedResult>(*std::move(e));
          }
        }
        extended_update.reference = extended;
      }
    } catch (const std::exception& e) {
      extended_update.extended.reset();
      post([controller, g = job.generation, m = QString::fromStdString(e.what())] {
        controller->on_failed({g, m, std::nullopt, true});
      });
    }
    extended_update.seconds = seconds_since(extended_start);
    const bool complete = extended_update.extended && !job.cancel->load();
    post([controller, complete, u = std::move(extended_update)]() mutable {
      if (complete) controller->on_extended(std::move(u));
      controller->on_job_done();
    });
  }
};

LiveController::LiveController(QObject* parent)
    : QObject(parent), worker_(std::make_shared<Worker>()) {
  debounce_.setSingleShot(true);
  debounce_.setInterval(30);
  connect(&debounce_, &QTimer::timeout, this, [this] {
    if (!running_) start_pending();
  });
  max_wait_.setSingleShot(true);
  max_wait_.setInterval(100);
  connect(&max_wait_, &QTimer::timeout, this, [this] {
    if (!running_) start_pending();  // else on_job_done() starts it
  });
  thread_ = new QThread;
  thread_->setObjectName("decotune-live");
  worker_context_ = new QObject;
  worker_context_->moveToThread(thread_);
  thread_->start();
}

LiveController::~LiveController() {
  debounce_.stop();
  max_wait_.stop();
  pending_.reset();
  if (running_cancel_) running_cancel_->store(true);
  thread_->quit();
  thread_->wait();
  delete worker_context_;
  delete thread_;
}

void LiveController::set_debounce_ms(int ms) { debounce_.setInterval(ms); }
int LiveController::debounce_ms() const { return debounce_.interval(); }
void LiveController::set_max_wait_ms(int ms) { max_wait_.setInterval(ms); }
int LiveController::max_wait_ms() const { return max_wait_.interval(); }

void LiveController::submit(const workbench::Request& request,
                            const std::optional<workbench::Request>& reference) {
  ++generation_;
  auto job = std::make_unique<Job>();
  job->generation = generation_;
  job->request = request;
  job->reference = reference;
  job->cancel = std::make_shared<std::atomic<bool>>(false);
  if (!pending_) {
    pending_since_.start();
    max_wait_.start();
  }
  pending_ = std::move(job);
  // Whatever runs now is stale: its extended stage stops early, its results are dropped.
  if (running_cancel_) running_cancel_->store(true);
  debounce_.start();
  update_busy();
}

bool LiveController::is_idle() const { return !running_ && !pending_ && !debounce_.isActive(); }

void LiveController::start_pending() {
  if (!pending_ || running_) return;
  std::shared_ptr<Job> job(std::move(pending_));
  debounce_.stop();
  max_wait_.stop();
  running_ = true;
  running_cancel_ = job->cancel;
  ++jobs_started_;
  QMetaObject::invokeMethod(
      worker_context_, [worker = worker_, job, self = this] { worker->run(*job, self); },
      Qt::QueuedConnection);
  update_busy();
}

void LiveController::on_live(LiveUpdate update) {
  // Delivered even when newer edits wait: nothing newer has been computed yet, and the latest
  // request runs next (a drag shows its progress).
  ++live_delivered_;
  emit live_ready(update);
}

void LiveController::on_extended(ExtendedUpdate update) {
  if (update.generation != generation_) {
    ++stale_dropped_;
    return;
  }
  ++extended_delivered_;
  emit extended_ready(update);
}

void LiveController::on_failed(FailedUpdate update) {
  if (update.generation != generation_) {
    ++stale_dropped_;
    return;
  }
  emit failed(update);
}

void LiveController::on_job_done() {
  running_ = false;
  running_cancel_.reset();
  const bool waited_long = pending_ && pending_since_.elapsed() >= max_wait_.interval();
  if (pending_ && (!debounce_.isActive() || waited_long)) start_pending();
  update_busy();
}

void LiveController::update_busy() {
  const bool busy = !is_idle();
  if (busy == busy_) return;
  busy_ = busy;
  emit busy_changed(busy);
}

}  // namespace decotune::gui
