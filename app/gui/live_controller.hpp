#pragma once
// Live recomputation: every edit submits a request; after a short quiet time (the debounce) the
// latest one is computed on a worker thread, never on the GUI thread. While edits keep coming
// (a slider drag) the debounce never ends, so a request that has waited the maximum wait is
// started anyway: a drag redraws as it goes. compute_live() first, whose result is delivered at
// once, then compute_extended(), which a newer submission cancels through its atomic flag. Each
// submission gets a generation number. Jobs run one at a time in the order they were started,
// so a fast stage that arrives is never older than the one shown: it is delivered even when
// newer edits are waiting (is_latest() tells), and the latest request is computed after it.
// A slow stage or a failure whose generation is not the latest is dropped. A compared set is
// computed beside the current one (and kept while its request does not change).
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QTimer>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

#include "decotune/analysis/rules.hpp"
#include "decotune/workbench/workbench.hpp"

class QThread;

namespace decotune::gui {

/// The fast stage of one generation.
struct LiveUpdate {
  std::uint64_t generation{0};
  workbench::Request request;
  std::shared_ptr<const workbench::LiveResult> live;
  /// The compared set's, when one was submitted and it could be computed.
  std::shared_ptr<const workbench::LiveResult> reference;
  QString reference_error;  ///< why the compared set could not be computed ("" when it could)
  double seconds{0.0};      ///< wall time of the stage
};

/// The slow stage of one generation.
struct ExtendedUpdate {
  std::uint64_t generation{0};
  std::shared_ptr<const workbench::ExtendedResult> extended;
  std::shared_ptr<const workbench::ExtendedResult> reference;
  double seconds{0.0};
};

/// A generation whose request could not be computed.
struct FailedUpdate {
  std::uint64_t generation{0};
  QString message;
  /// The rules, when the set's rules could still be checked (they need no simulation).
  std::optional<analysis::CheckReport> check;
  /// Only the slow stage failed; the fast stage was delivered.
  bool extended_only{false};
};

class LiveController : public QObject {
  Q_OBJECT

 public:
  explicit LiveController(QObject* parent = nullptr);
  /// Cancels the running stage and waits for the worker thread to end.
  ~LiveController() override;
  LiveController(const LiveController&) = delete;
  LiveController& operator=(const LiveController&) = delete;

  /// The quiet time after a submission before it is computed (ms); 30 by default.
  void set_debounce_ms(int ms);
  int debounce_ms() const;
  /// The longest a submission waits for edits to stop before it is started anyway (ms); 100 by
  /// default.
  void set_max_wait_ms(int ms);
  int max_wait_ms() const;

  /// Schedules `request` (and `reference`, to compare with) as a new generation; a running
  /// extended stage of an older one is cancelled.
  void submit(const workbench::Request& request,
              const std::optional<workbench::Request>& reference = std::nullopt);

  /// The generation of the latest submission (0 before the first).
  std::uint64_t generation() const noexcept { return generation_; }
  /// Whether `generation` is the latest submission's (else newer edits wait to be computed).
  bool is_latest(std::uint64_t generation) const noexcept { return generation == generation_; }
  /// Nothing waiting, nothing running.
  bool is_idle() const;

  /// Counters, for the status bar and the tests.
  int jobs_started() const noexcept { return jobs_started_; }
  int live_delivered() const noexcept { return live_delivered_; }
  int extended_delivered() const noexcept { return extended_delivered_; }
  int stale_dropped() const noexcept { return stale_dropped_; }

 signals:
  void live_ready(const decotune::gui::LiveUpdate& update);
  void extended_ready(const decotune::gui::ExtendedUpdate& update);
  void failed(const decotune::gui::FailedUpdate& update);
  /// Computing started (true) or everything submitted is done (false).
  void busy_changed(bool busy);

 private:
  struct Job;
  struct Worker;

  void start_pending();
  void on_live(LiveUpdate update);
  void on_extended(ExtendedUpdate update);
  void on_failed(FailedUpdate update);
  void on_job_done();
  void update_busy();

  QTimer debounce_;
  QTimer max_wait_;
  QElapsedTimer pending_since_;  ///< since the oldest submission not yet started
  QThread* thread_{nullptr};
  QObject* worker_context_{nullptr};  ///< lives in thread_; the jobs run as its events
  std::shared_ptr<Worker> worker_;    ///< the compared set's cache, used on the worker only
  std::uint64_t generation_{0};
  std::unique_ptr<Job> pending_;
  bool running_{false};
  bool busy_{false};
  std::shared_ptr<std::atomic<bool>> running_cancel_;
  int jobs_started_{0};
  int live_delivered_{0};
  int extended_delivered_{0};
  int stale_dropped_{0};
};

}  // namespace decotune::gui
