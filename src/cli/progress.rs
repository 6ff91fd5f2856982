//! Progress bars on stderr: one bar per stage, its length set to the stage's real
//! total before anything is counted, its count never past that total, finished at the
//! total; long writes counted in bytes. Drawn only when stderr is a terminal and not
//! under `--quiet`, so a log or a pipe never receives bar text.

use std::io::IsTerminal;
use std::path::Path;

use anyhow::Context;
use georibbon::export::{self, Format};
use georibbon::fsutil::CountingWriter;
use georibbon::gocad::{self, Object};
use georibbon::pipeline::Progress;
use indicatif::{HumanBytes, ProgressBar, ProgressDrawTarget, ProgressStyle};

/// What a stage counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Unit {
    /// Steps (traces, stations): `name 3/118`.
    Steps,
    /// Bytes written, total unknown: `name 12.40 MiB`.
    Bytes,
}

/// The count of one stage, as its bar shows it: kept within the stage's total.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct StageCount {
    name: String,
    /// The total of a stage counted in steps (`None`: unknown, nothing counted shown).
    total: Option<u64>,
    pos: u64,
    unit: Unit,
}

impl StageCount {
    /// A stage of `total` steps (0: unknown).
    pub(crate) fn steps(name: &str, total: u64) -> Self {
        StageCount {
            name: name.to_string(),
            total: (total > 0).then_some(total),
            pos: 0,
            unit: Unit::Steps,
        }
    }

    /// A stage counted in bytes.
    pub(crate) fn bytes(name: &str) -> Self {
        StageCount {
            name: name.to_string(),
            total: None,
            pos: 0,
            unit: Unit::Bytes,
        }
    }

    /// `n` more done; a count in steps stops at the total.
    pub(crate) fn advance(&mut self, n: u64) {
        self.pos = self.pos.saturating_add(n);
        if let Some(t) = self.total {
            self.pos = self.pos.min(t);
        }
    }

    /// The stage is over: a count in steps shows its total.
    pub(crate) fn finish(&mut self) {
        if let Some(t) = self.total {
            self.pos = t;
        }
    }

    /// The position shown.
    #[cfg(test)]
    pub(crate) fn pos(&self) -> u64 {
        self.pos
    }

    /// The text of the bar: `tying stations 3/118`, `reading stations`,
    /// `writing out/r.ts (1/2) 12.40 MiB`.
    pub(crate) fn text(&self) -> String {
        match (self.unit, self.total) {
            (Unit::Steps, Some(t)) => format!("{} {}/{t}", self.name, self.pos),
            (Unit::Steps, None) => self.name.clone(),
            (Unit::Bytes, _) => format!("{} {}", self.name, HumanBytes(self.pos)),
        }
    }
}

/// Whether bars are drawn: not under `--quiet`, and only on a terminal.
pub(crate) fn bars_shown(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// Progress bars on stderr (none with --quiet or when stderr is not a terminal): a new
/// bar for each stage.
pub struct Bars {
    shown: bool,
    current: Option<(ProgressBar, StageCount)>,
}

impl Bars {
    /// New bars; `quiet` hides them.
    pub fn new(quiet: bool) -> Self {
        Bars {
            shown: bars_shown(quiet),
            current: None,
        }
    }

    fn start(&mut self, count: StageCount) {
        self.end_stage();
        let target = if self.shown {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        // The whole text is the message, so the bar shows exactly `StageCount::text`.
        let bar = ProgressBar::with_draw_target(None, target);
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_message(count.text());
        bar.tick();
        self.current = Some((bar, count));
    }

    fn end_stage(&mut self) {
        if let Some((bar, mut count)) = self.current.take() {
            count.finish();
            bar.set_message(count.text());
            bar.finish_and_clear();
        }
    }
}

impl Progress for Bars {
    fn stage(&mut self, name: &str, total: u64) {
        self.start(StageCount::steps(name, total));
    }
    fn stage_bytes(&mut self, name: &str) {
        self.start(StageCount::bytes(name));
    }
    fn advance(&mut self, n: u64) {
        if let Some((bar, count)) = &mut self.current {
            count.advance(n);
            bar.set_message(count.text());
        }
    }
}

impl Drop for Bars {
    fn drop(&mut self) {
        self.end_stage();
    }
}

/// Write `objects` to `path` in `format` (atomically), a bar showing the bytes written.
pub(crate) fn write_objects(
    path: &Path,
    objects: &[Object],
    format: Format,
    quiet: bool,
) -> anyhow::Result<()> {
    write_with_bar(path, quiet, |mut w| match format {
        Format::Gocad => gocad::write(&mut w, objects).map_err(anyhow::Error::from),
        f => export::write(&mut w, objects, f).map_err(anyhow::Error::from),
    })
}

/// Fill `path` atomically (see [`georibbon::fsutil::write_atomic_streamed`]) through
/// `fill`, a bar showing the bytes written.
pub(crate) fn write_with_bar<F>(path: &Path, quiet: bool, fill: F) -> anyhow::Result<()>
where
    F: FnOnce(&mut dyn std::io::Write) -> anyhow::Result<()>,
{
    let mut bars = Bars::new(quiet);
    bars.stage_bytes(&format!("writing {}", path.display()));
    georibbon::fsutil::write_atomic_streamed::<anyhow::Error, _>(path, |w| {
        let mut counted = CountingWriter::new(w, |n| bars.advance(n));
        fill(&mut counted)
    })
    .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_fits_its_bar_and_finishes_at_the_total() {
        let mut c = StageCount::steps("orienting and building ribbons", 3);
        assert_eq!(c.text(), "orienting and building ribbons 0/3");
        c.advance(2);
        assert_eq!(c.text(), "orienting and building ribbons 2/3");
        // More steps than the total (a stage that counts too much) stay within the bar.
        c.advance(62);
        assert_eq!(c.pos(), 3, "{c:?}");
        assert_eq!(c.text(), "orienting and building ribbons 3/3");
        // A stage left early shows its total when it ends.
        let mut s = StageCount::steps("tying stations", 118);
        s.advance(5);
        s.finish();
        assert_eq!(s.text(), "tying stations 118/118");
        // An unknown total shows no count at all (never `0/118` nor `64/0`).
        let mut r = StageCount::steps("reading stations", 0);
        r.advance(7);
        r.finish();
        assert_eq!(r.text(), "reading stations");
    }

    #[test]
    fn a_write_is_counted_in_bytes() {
        let mut c = StageCount::bytes("writing out/r.ts (1/2)");
        c.advance(3 * 1024 * 1024);
        c.advance(512 * 1024);
        assert_eq!(c.pos(), 3_670_016);
        assert_eq!(c.text(), "writing out/r.ts (1/2) 3.50 MiB");
        c.finish();
        assert_eq!(c.pos(), 3_670_016, "bytes have no total to jump to");
    }

    #[test]
    fn bars_count_what_the_stages_report() {
        // Hidden bars (as under --quiet) keep the same counts.
        let mut b = Bars::new(true);
        assert!(!b.shown);
        b.stage("tying stations", 4);
        b.advance(1);
        b.advance(9);
        let (_, c) = b.current.as_ref().unwrap();
        assert_eq!(c.text(), "tying stations 4/4");
        b.stage_bytes("writing a.ts (1/1)");
        b.advance(2048);
        let (_, c) = b.current.as_ref().unwrap();
        assert_eq!(c.text(), "writing a.ts (1/1) 2.00 KiB");
    }
}
