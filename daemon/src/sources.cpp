// Builds the configured FrameSource. The only place that knows every driver.
#include "rapport/daemon/pipeline.hpp"
#include "rapport/drivers/camera/replay/replay_source.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#ifdef RAPPORT_HAVE_ARAVIS
#include "rapport/drivers/camera/aravis/aravis_source.hpp"
#endif

namespace rapport::daemon {

Result<std::unique_ptr<hal::FrameSource>> make_source(const Config& c) {
  using R = Result<std::unique_ptr<hal::FrameSource>>;
  switch (c.source.kind) {
    case SourceKind::Synthetic: {
      auto scenario = c.source.scenario.empty() ? drivers::synthetic::default_scenario()
                                                : drivers::synthetic::load_scenario(c.source.scenario);
      if (!scenario) return R::error("scenario: " + scenario.message());
      drivers::synthetic::SyntheticOptions o;
      o.pacing = c.source.realtime_pace ? drivers::synthetic::Pacing::Realtime
                                        : drivers::synthetic::Pacing::AsFastAsPossible;
      o.seed = c.source.seed;
      return std::unique_ptr<hal::FrameSource>(
          std::make_unique<drivers::synthetic::SyntheticSource>(std::move(scenario.value()), o));
    }
    case SourceKind::Replay: {
      drivers::ReplayOptions o;
      o.dir = c.source.replay_dir;
      o.pace = c.source.replay_recorded_speed ? drivers::ReplayOptions::Pace::Recorded
                                              : drivers::ReplayOptions::Pace::Fast;
      o.loop = c.source.replay_loop;
      return std::unique_ptr<hal::FrameSource>(std::make_unique<drivers::ReplaySource>(o));
    }
    case SourceKind::Aravis:
#ifdef RAPPORT_HAVE_ARAVIS
    {
      drivers::AravisOptions o;
      o.camera = c.source.camera;
      o.calibration_path = c.source.calibration;
      o.fps = c.pipeline.fps;
      return std::unique_ptr<hal::FrameSource>(std::make_unique<drivers::AravisSource>(o));
    }
#else
      return R::error("this build has no Aravis support");
#endif
  }
  return R::error("unknown source kind");
}

}  // namespace rapport::daemon
