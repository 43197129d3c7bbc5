// The encode's progress, for EncodeParams::progress: a share of the work
// that only grows, made of units (candidates, line stages) and of the trials
// coded since the last unit ended (each moving the bar a little, never past
// the next unit), and the stop the callback may ask for, which every trial
// checks (trial_coder.h) so that an encode stops within a trial.
#pragma once
#include <atomic>
#include <functional>
#include <mutex>

namespace gtri {

class ProgressMeter {
public:
    explicit ProgressMeter(std::function<bool(float)> callback) : callback_(std::move(callback)) {}
    // The whole encode's units; reports 0.
    void start(int units);
    void add_units(int n);   // more units than planned (the lattice escalation)
    // Units of a later stage (the texture layer's trials) that start() adds
    // to the ones it is given.
    void reserve_units(int n);
    void unit_done();
    void trial_done();
    void finish();           // reports 1 (unless stopped)
    // The stage to come fills the share [base, base + span] of the bar: its
    // own start .. finish map there (a stage that may be the whole encode or
    // its first part; set (0, 1) before a finish that ends the encode).
    void set_stage(float base, float span);
    bool stopped() const { return stopped_.load(std::memory_order_relaxed); }

private:
    void report_locked();
    std::function<bool(float)> callback_;
    std::mutex mutex_;
    int units_ = 1, done_ = 0, trials_ = 0, reserved_ = 0;
    float base_ = 0.0f, span_ = 1.0f;
    float last_ = -1.0f;
    std::atomic<bool> stopped_{false};
};

}  // namespace gtri
