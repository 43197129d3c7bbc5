// FitCache (fit.h): the fits of one candidate by (count, recipe), with their last use.
#include "enc/fit.h"

namespace gtri {

std::shared_ptr<Fit> FitCache::find(const FitKey& key) {
    auto it = fits_.find(key);
    if (it == fits_.end()) return nullptr;
    used_[key] = ++clock_;
    return it->second;
}

void FitCache::insert(const FitKey& key, std::shared_ptr<Fit> fit) {
    fits_[key] = std::move(fit);
    used_[key] = ++clock_;
}

bool FitCache::oldest_samples_fit_over(size_t limit, const FitKey& keep, FitKey& oldest) const {
    if (limit == 0) return false;
    size_t n = 0;
    bool found = false;
    for (const auto& [key, f] : fits_) {
        if (!samples_kind(key.kind)) continue;
        ++n;
        if (key.count == keep.count && key.kind == keep.kind) continue;
        if (!found || used_.at(key) < used_.at(oldest)) {
            oldest = key;
            found = true;
        }
    }
    return n > limit && found;
}

void FitCache::erase(const FitKey& key) {
    fits_.erase(key);
    used_.erase(key);
}

void FitCache::forget(FitKind kind, int keep) {
    for (auto it = fits_.begin(); it != fits_.end();) {
        if (it->first.kind == kind && it->first.count != keep) {
            used_.erase(it->first);
            it = fits_.erase(it);
        } else {
            ++it;
        }
    }
}

void FitCache::clear() {
    fits_.clear();
    used_.clear();
}

}  // namespace gtri
