#include "track_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rapport::eval {

using ojson = nlohmann::ordered_json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

float gate_of(const TruthHead& t) noexcept { return std::max(kGateFaceWidths * t.face_width_px, kGateMinPx); }

float dist(cv::Point2f a, cv::Point2f b) noexcept { return std::hypot(a.x - b.x, a.y - b.y); }

double ratio(std::int64_t a, std::int64_t b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : kNaN; }

ojson num(double v) { return std::isfinite(v) ? ojson(std::round(v * 10000.0) / 10000.0) : ojson(nullptr); }

template <typename T, typename Key>
void require_unique(std::span<const T> items, Key key, const char* what) {
  for (std::size_t i = 0; i < items.size(); ++i)
    for (std::size_t j = i + 1; j < items.size(); ++j)
      if (key(items[i]) == key(items[j]))
        throw std::invalid_argument(std::string("TrackScorer: ") + what + " " + std::to_string(key(items[i])) +
                                    " twice in one frame");
}

bool finite(cv::Point2f p, float w) noexcept { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(w); }

}  // namespace

void TrackMetrics::update_rmse() {
  const auto n = static_cast<double>(error_frames);
  rmse_px = error_frames > 0 ? std::sqrt(sum_sq_px / n) : kNaN;
  size_rmse_px = error_frames > 0 ? std::sqrt(sum_sq_size_px / n) : kNaN;
}

void TrackMetrics::add(const TrackMetrics& o) {
  frames += o.frames;
  truth_visible += o.truth_visible;
  matched += o.matched;
  lost_frames += o.lost_frames;
  id_switches += o.id_switches;
  reacquired += o.reacquired;
  track_frames += o.track_frames;
  false_tracks += o.false_tracks;
  coasting_frames += o.coasting_frames;
  tracks += o.tracks;
  error_frames += o.error_frames;
  drift_frames += o.drift_frames;
  sum_sq_px += o.sum_sq_px;
  sum_sq_size_px += o.sum_sq_size_px;
  max_error_px = std::max(max_error_px, o.max_error_px);
  update_rmse();
}

void TrackScorer::add_frame(std::span<const TruthHead> truth, std::span<const TrackedHead> tracks) {
  require_unique(
      truth, [](const TruthHead& t) { return t.person; }, "person");
  require_unique(
      tracks, [](const TrackedHead& t) { return t.id; }, "track id");
  // One NaN would silently turn the whole RMSE into NaN.
  for (const TruthHead& t : truth)
    if (t.visible && !finite(t.head_px, t.face_width_px))
      throw std::invalid_argument("TrackScorer: visible person " + std::to_string(t.person) + " is not finite");
  for (const TrackedHead& t : tracks)
    if (!finite(t.head_px, t.face_width_px))
      throw std::invalid_argument("TrackScorer: track " + std::to_string(t.id) + " is not finite");
  ++m_.frames;
  m_.track_frames += static_cast<std::int64_t>(tracks.size());

  const auto alive = [&](int id) {
    return std::any_of(tracks.begin(), tracks.end(), [id](const TrackedHead& t) { return t.id == id; });
  };
  // A track missing from this frame has ended: forget its binding so a reused
  // id starts afresh rather than inheriting someone else's person.
  std::erase_if(bound_, [&](const auto& kv) { return !alive(kv.first); });
  for (const TrackedHead& t : tracks)
    if (bound_.emplace(t.id, -1).second) ++m_.tracks;

  pairs_.clear();
  for (std::size_t j = 0; j < truth.size(); ++j) {
    if (!truth[j].visible) continue;
    ++m_.truth_visible;
    const float gate = gate_of(truth[j]);
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      const float d = dist(tracks[i].head_px, truth[j].head_px);
      if (d <= gate) pairs_.push_back({d, i, j});
    }
  }
  // Index tie-breaks keep the result independent of the sort's stability.
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) {
    if (a.d != b.d) return a.d < b.d;
    if (a.track != b.track) return a.track < b.track;
    return a.truth < b.truth;
  });
  track_match_.assign(tracks.size(), -1);
  truth_match_.assign(truth.size(), -1);
  for (const Pair& p : pairs_) {
    if (track_match_[p.track] >= 0 || truth_match_[p.truth] >= 0) continue;
    track_match_[p.track] = static_cast<int>(p.truth);
    truth_match_[p.truth] = static_cast<int>(p.track);
  }

  for (std::size_t j = 0; j < truth.size(); ++j) {
    if (!truth[j].visible) continue;
    if (truth_match_[j] < 0) {
      ++m_.lost_frames;
      continue;
    }
    ++m_.matched;
    const int person = truth[j].person;
    const int id = tracks[static_cast<std::size_t>(truth_match_[j])].id;
    const auto last = last_track_.find(person);
    if (last != last_track_.end() && last->second != id) {
      // Only a previous track that still exists makes this a confusion of
      // identities; a dead one could not have kept the person.
      if (alive(last->second)) ++m_.id_switches;
      else ++m_.reacquired;
    }
    last_track_[person] = id;
    int& b = bound_[id];
    if (b < 0) b = person;
  }

  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const bool unmatched = track_match_[i] < 0;
    m_.false_tracks += unmatched;
    const int person = bound_[tracks[i].id];
    if (person < 0) continue;
    const auto t = std::find_if(truth.begin(), truth.end(),
                                [person](const TruthHead& h) { return h.person == person; });
    if (t == truth.end()) continue;  // bound person gone: nothing to measure against
    if (!t->visible) {               // hidden: nothing to measure against either
      m_.coasting_frames += unmatched;
      continue;
    }
    const double e = dist(tracks[i].head_px, t->head_px);
    const double es = static_cast<double>(tracks[i].face_width_px) - static_cast<double>(t->face_width_px);
    ++m_.error_frames;
    m_.sum_sq_px += e * e;
    m_.sum_sq_size_px += es * es;
    m_.max_error_px = std::max(m_.max_error_px, e);
    if (e > static_cast<double>(gate_of(*t))) ++m_.drift_frames;
  }
}

TrackMetrics TrackScorer::result() const {
  TrackMetrics r = m_;
  r.update_rmse();
  return r;
}

ojson to_json(const TrackMetrics& m) {
  ojson j = ojson::object();
  j["rmse_px"] = num(m.rmse_px);
  j["size_rmse_px"] = num(m.size_rmse_px);
  j["id_switches"] = m.id_switches;
  j["lost_frames"] = m.lost_frames;
  j["lost_fraction"] = num(ratio(m.lost_frames, m.truth_visible));
  j["reacquired"] = m.reacquired;
  j["false_tracks"] = m.false_tracks;
  j["coasting_frames"] = m.coasting_frames;
  j["recall"] = num(ratio(m.matched, m.truth_visible));
  j["track_precision"] = num(ratio(m.track_frames - m.false_tracks, m.track_frames));
  j["max_error_px"] = num(m.error_frames > 0 ? m.max_error_px : kNaN);
  j["drift_frames"] = m.drift_frames;
  j["frames"] = m.frames;
  j["truth_visible"] = m.truth_visible;
  j["matched"] = m.matched;
  j["tracks"] = m.tracks;
  j["track_frames"] = m.track_frames;
  j["error_frames"] = m.error_frames;
  return j;
}

namespace {

struct Extractor {
  const char* name;
  double (*get)(const TrackMetrics&);
};

constexpr Extractor kSeedMetrics[] = {
    {"rmse_px", [](const TrackMetrics& m) { return m.rmse_px; }},
    {"size_rmse_px", [](const TrackMetrics& m) { return m.size_rmse_px; }},
    {"id_switches", [](const TrackMetrics& m) { return static_cast<double>(m.id_switches); }},
    {"lost_frames", [](const TrackMetrics& m) { return static_cast<double>(m.lost_frames); }},
    {"lost_fraction", [](const TrackMetrics& m) { return ratio(m.lost_frames, m.truth_visible); }},
    {"reacquired", [](const TrackMetrics& m) { return static_cast<double>(m.reacquired); }},
    {"false_tracks", [](const TrackMetrics& m) { return static_cast<double>(m.false_tracks); }},
    {"recall", [](const TrackMetrics& m) { return ratio(m.matched, m.truth_visible); }},
};

Spread spread_of(std::span<const TrackMetrics> runs, double (*get)(const TrackMetrics&)) {
  Spread s;
  double sum = 0.0;
  for (const TrackMetrics& r : runs) {
    const double v = get(r);
    if (!std::isfinite(v)) continue;
    s.min = s.n == 0 ? v : std::min(s.min, v);
    s.max = s.n == 0 ? v : std::max(s.max, v);
    sum += v;
    ++s.n;
  }
  if (s.n == 0) return {0, kNaN, kNaN, kNaN, kNaN};
  s.mean = sum / static_cast<double>(s.n);
  double ss = 0.0;
  for (const TrackMetrics& r : runs) {
    const double v = get(r);
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  }
  s.sd = s.n > 1 ? std::sqrt(ss / static_cast<double>(s.n - 1)) : 0.0;
  return s;
}

}  // namespace

SeedSummary summarize_seeds(std::span<const TrackMetrics> per_seed) {
  SeedSummary s;
  s.seeds = static_cast<std::int64_t>(per_seed.size());
  for (const Extractor& e : kSeedMetrics) s.metrics.emplace_back(e.name, spread_of(per_seed, e.get));
  for (const TrackMetrics& r : per_seed) s.pooled.add(r);
  s.pooled.update_rmse();
  return s;
}

ojson to_json(const SeedSummary& s) {
  ojson j = ojson::object();
  j["seeds"] = s.seeds;
  for (const auto& [name, sp] : s.metrics) {
    ojson o = ojson::object();
    o["mean"] = num(sp.mean);
    o["sd"] = num(sp.sd);
    o["min"] = num(sp.min);
    o["max"] = num(sp.max);
    o["n"] = sp.n;
    j[name] = std::move(o);
  }
  j["pooled"] = to_json(s.pooled);
  return j;
}

ojson seeds_json(std::span<const TrackMetrics> per_seed) { return to_json(summarize_seeds(per_seed)); }

}  // namespace rapport::eval
