#include "measure/onset.hpp"

#include <cmath>

namespace granflow::measure {

void OnsetDetector::add(const OnsetPoint& p, bool any_exited) {
    if (any_exited && !t_first_exit_) t_first_exit_ = p.t;
    pts_.push_back(p);
    if (!res_.contacts_crossing && t_first_exit_ && std::isfinite(p.window_contacts)) {
        // Running mean of the window contact number over the last contacts_average seconds.
        double sum = 0;
        int n = 0;
        for (std::size_t k = pts_.size(); k-- > 0 && pts_[k].t > p.t - c_.contacts_average - 1e-12;) {
            if (std::isfinite(pts_[k].window_contacts)) {
                sum += pts_[k].window_contacts;
                ++n;
            }
        }
        if (n > 0 && sum / n >= c_.contacts_level) res_.contacts_crossing = p.t;
    }
    if (!res_.onset) evaluate();
}

void OnsetDetector::evaluate() {
    if (!t_first_exit_ || rate_ <= 0) return;
    const double search_from = *t_first_exit_ + c_.window;
    while (start_ < pts_.size() && pts_[start_].t < search_from) ++start_;
    // Test every window [t_s, t_s + window] that is complete.
    while (start_ < pts_.size() && pts_.back().t >= pts_[start_].t + c_.window - 1e-12) {
        const double t0 = pts_[start_].t;
        double st = 0, sn = 0, stt = 0, stn = 0, out = 0;
        int m = 0;
        for (std::size_t k = start_; k < pts_.size() && pts_[k].t <= t0 + c_.window + 1e-12; ++k) {
            const double t = pts_[k].t - t0, n = pts_[k].n_channel;
            st += t;
            sn += n;
            stt += t * t;
            stn += t * n;
            out += pts_[k].outflow_rate;
            ++m;
        }
        if (m >= 3) {
            // Least-squares slope of n_channel against t over the window.
            const double slope = (m * stn - st * sn) / (m * stt - st * st);
            if (slope >= c_.rise_fraction * rate_ && out / m < c_.outflow_fraction * rate_) {
                res_.onset = t0;
                return;
            }
        }
        ++start_;
    }
}

}  // namespace granflow::measure
