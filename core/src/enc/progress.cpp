#include "enc/progress.h"

#include <algorithm>

namespace gtri {

void ProgressMeter::start(int units) {
    std::lock_guard<std::mutex> lock(mutex_);
    units_ = std::max(1, units + reserved_);
    done_ = trials_ = 0;
    report_locked();
}

void ProgressMeter::add_units(int n) {
    std::lock_guard<std::mutex> lock(mutex_);
    units_ += n;
}

void ProgressMeter::reserve_units(int n) {
    std::lock_guard<std::mutex> lock(mutex_);
    reserved_ += n;
}

void ProgressMeter::unit_done() {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = std::min(done_ + 1, units_);
    trials_ = 0;
    report_locked();
}

void ProgressMeter::trial_done() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++trials_;
    // (Reported every fourth trial: a trial is milliseconds at small sizes.)
    if (trials_ % 4 == 0) report_locked();
}

void ProgressMeter::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = units_;
    trials_ = 0;
    report_locked();
}

void ProgressMeter::set_stage(float base, float span) {
    std::lock_guard<std::mutex> lock(mutex_);
    base_ = base;
    span_ = span;
}

void ProgressMeter::report_locked() {
    if (!callback_ || stopped()) return;
    // Within a unit the trials approach its end but never reach it: 1 - 1/(1 + t/32).
    const float partial = done_ >= units_ ? 0.0f : 1.0f - 1.0f / (1.0f + float(trials_) / 32.0f);
    const float share = std::min(1.0f, base_ + span_ * (float(done_) + partial) / float(units_));
    if (share <= last_) return;  // (last_ starts below 0: the first report is 0)
    last_ = share;
    if (callback_(share)) stopped_ = true;
}

}  // namespace gtri
