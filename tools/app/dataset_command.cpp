// `tof dataset`: the thin CLI over run_dataset (tools/app/dataset.h).
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/app/cli_options.h"
#include "tools/app/dataset.h"
#include "tools/app/progress.h"

namespace tof::app {

void add_dataset_command(CLI::App& app) {
  struct Options {
    std::string manifest, out, shard = "0/1", quality;
    int threads = 0;
    bool index_only = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* d =
      app.add_subcommand("dataset", "render a synthetic multipath dataset from a JSON manifest (docs/formats.md)");
  d->add_option("manifest", o->manifest, "dataset manifest (JSON)")->required()->check(CLI::ExistingFile);
  d->add_option("--out", o->out, "dataset folder")->required();
  d->add_option("--shard", o->shard, "render items i with i mod n == k (Slurm: $SLURM_ARRAY_TASK_ID/n)")
      ->capture_default_str();
  d->add_option("--quality", o->quality, "a key of the manifest's quality_spp (default: its \"quality\")");
  d->add_option("--threads", o->threads, "render threads (0 = all cores)")->capture_default_str();
  d->add_flag("--index-only", o->index_only, "only rebuild index.jsonl from the finished items");
  d->callback([o] {
    const Manifest m = load_manifest(o->manifest);
    DatasetOptions opt;
    opt.out_dir = o->out;
    opt.shard = parse_shard(o->shard);
    opt.threads = o->threads;
    if (!o->quality.empty()) opt.quality = o->quality;
    opt.index_only = o->index_only;
    const DatasetSummary s = run_dataset(m, opt, [](int done, int total, double seconds) {
      const double rate = done / std::max(seconds, 1e-9);
      std::fprintf(stderr, "dataset: %d/%d items, %.3g items/s, %s left\n", done, total, rate,
                   format_duration((total - done) / std::max(rate, 1e-12)).c_str());
    });
    if (o->index_only) {
      std::printf("%s/index.jsonl: %d items\n", o->out.c_str(), s.indexed);
      return;
    }
    std::printf(
        "dataset %s shard %d/%d: %d items rendered, %d already done, %s; %.4g items/hour; peak memory %.1f MB; "
        "index.jsonl lists %d of %d items\n",
        m.name.c_str(), opt.shard.index, opt.shard.count, s.rendered, s.skipped, format_duration(s.seconds).c_str(),
        s.rendered > 0 ? 3600.0 * s.rendered / s.seconds : 0.0, s.peak_rss_kb / 1024.0, s.indexed, m.items);
    if (m.noise_draws > 1 && s.rendered > 0)
      std::printf("noise draws: %d per render; captures %.3g s per item, each further draw %.3g s (%.3g x a capture)\n",
                  m.noise_draws, s.render_seconds / s.rendered, s.draw_seconds / (s.rendered * (m.noise_draws - 1.0)),
                  s.draw_seconds / ((m.noise_draws - 1.0) * std::max(s.render_seconds, 1e-12)));
  });
}

}  // namespace tof::app
