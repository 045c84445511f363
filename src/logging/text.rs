//! The text log format, written fast: the layout of `tracing-subscriber`'s default format
//! without colours, byte for byte, for the lines the service writes most.
//!
//! The default formatter styles every piece of a line (even with colours off it goes through
//! the styling code), formats the time through a calendar computation on every line, and
//! writes each string through `Debug`. Here, for a line outside any span with fields of plain
//! values, the date and the time of day are computed once a second, and a string with nothing
//! to escape is written as it is between quotes, which is what `Debug` writes for it. Every
//! other line (in a span, from the `log` crate) and every other value (floats, errors, `Debug`
//! and `Display` values, strings with characters to escape, the message) is handed to the
//! default formatter's own code, so the two formats cannot differ.

use std::cell::Cell;
use std::fmt::{self, Write as _};
use std::time::{SystemTime, UNIX_EPOCH};

use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::field::{RecordFields, VisitOutput};
use tracing_subscriber::fmt::format::{DefaultVisitor, Format, Full, Writer};
use tracing_subscriber::fmt::time::{FormatTime as _, SystemTime as DefaultTime};
use tracing_subscriber::fmt::{FmtContext, FormatEvent, FormatFields};
use tracing_subscriber::registry::LookupSpan;

/// The event format: see the module's documentation.
#[derive(Debug, Default)]
pub struct TextLine {
    /// The default format, for the lines not written here.
    full: Format<Full, DefaultTime>,
}

impl<S, N> FormatEvent<S, N> for TextLine
where
    S: Subscriber + for<'a> LookupSpan<'a>,
    N: for<'a> FormatFields<'a> + 'static,
{
    fn format_event(
        &self,
        ctx: &FmtContext<'_, S, N>,
        mut writer: Writer<'_>,
        event: &Event<'_>,
    ) -> fmt::Result {
        let meta = event.metadata();
        let from_log = meta.fields().field("log.target").is_some();
        if writer.has_ansi_escapes() || from_log || ctx.event_scope().is_some() {
            return self.full.format_event(ctx, writer, event);
        }
        write_timestamp(&mut writer)?;
        writer.write_str(level_text(meta.level()))?;
        writer.write_str(meta.target())?;
        writer.write_str(": ")?;
        ctx.format_fields(writer.by_ref(), event)?;
        writer.write_char('\n')
    }
}

/// The level as the default format writes it, padded to five characters, with the space
/// after it.
fn level_text(level: &Level) -> &'static str {
    match *level {
        Level::ERROR => "ERROR ",
        Level::WARN => " WARN ",
        Level::INFO => " INFO ",
        Level::DEBUG => "DEBUG ",
        Level::TRACE => "TRACE ",
    }
}

/// The field format: see the module's documentation.
#[derive(Debug, Default, Clone, Copy)]
pub struct TextFields;

impl<'w> FormatFields<'w> for TextFields {
    fn format_fields<R: RecordFields>(&self, writer: Writer<'w>, fields: R) -> fmt::Result {
        let mut visitor = TextVisitor {
            writer,
            is_empty: true,
            result: Ok(()),
        };
        fields.record(&mut visitor);
        visitor.result
    }
}

/// Writes `name=value` pairs separated by spaces, as the default visitor does.
struct TextVisitor<'w> {
    writer: Writer<'w>,
    is_empty: bool,
    result: fmt::Result,
}

impl TextVisitor<'_> {
    /// Whether the field is one this visitor writes itself: a plain name, not the message
    /// and not the `log` crate's metadata.
    fn writes(field: &Field) -> bool {
        let name = field.name();
        name != "message" && !name.starts_with("log.") && !name.starts_with("r#")
    }

    /// The separating space and `name=`.
    fn start(&mut self, field: &Field) -> fmt::Result {
        if self.is_empty {
            self.is_empty = false;
        } else {
            self.writer.write_char(' ')?;
        }
        self.writer.write_str(field.name())?;
        self.writer.write_char('=')
    }

    /// `name=value` with `value` as written (an integer's or a boolean's `Display`, which is
    /// also its `Debug`).
    fn plain(&mut self, field: &Field, value: &str) {
        if self.result.is_ok() {
            self.result = self
                .start(field)
                .and_then(|()| self.writer.write_str(value));
        }
    }

    /// The message, bare, as the default visitor writes it: its `Debug` (for a message given
    /// as format arguments, its text), with terminal control characters escaped when the
    /// writer asks for it.
    fn message(&mut self, value: &dyn fmt::Debug) {
        if self.result.is_err() {
            return;
        }
        if self.is_empty {
            self.is_empty = false;
        } else if let Err(err) = self.writer.write_char(' ') {
            self.result = Err(err);
            return;
        }
        self.result = if self.writer.sanitizes_ansi_escapes() {
            write!(Sanitizing(&mut self.writer), "{value:?}")
        } else {
            write!(self.writer, "{value:?}")
        };
    }

    /// The field written by the default visitor.
    fn delegate(&mut self, record: impl FnOnce(&mut DefaultVisitor<'_>)) {
        if self.result.is_err() {
            return;
        }
        let mut visitor = DefaultVisitor::new(self.writer.by_ref(), self.is_empty);
        record(&mut visitor);
        self.result = visitor.finish();
        self.is_empty = false;
    }
}

/// Whether `Debug` writes `value` as it is between quotes: printable ASCII but `"` and `\`.
fn needs_no_escape(value: &str) -> bool {
    value
        .bytes()
        .all(|b| (b' '..=b'~').contains(&b) && b != b'"' && b != b'\\')
}

impl Visit for TextVisitor<'_> {
    fn record_str(&mut self, field: &Field, value: &str) {
        if Self::writes(field) && needs_no_escape(value) {
            if self.result.is_ok() {
                self.result = self.start(field).and_then(|()| {
                    self.writer.write_char('"')?;
                    self.writer.write_str(value)?;
                    self.writer.write_char('"')
                });
            }
        } else if !field.name().starts_with("log.") {
            self.delegate(|v| v.record_str(field, value));
        }
    }

    fn record_u64(&mut self, field: &Field, value: u64) {
        if Self::writes(field) {
            self.plain(field, itoa::Buffer::new().format(value));
        } else if !field.name().starts_with("log.") {
            self.delegate(|v| v.record_u64(field, value));
        }
    }

    fn record_i64(&mut self, field: &Field, value: i64) {
        if Self::writes(field) {
            self.plain(field, itoa::Buffer::new().format(value));
        } else if !field.name().starts_with("log.") {
            self.delegate(|v| v.record_i64(field, value));
        }
    }

    fn record_bool(&mut self, field: &Field, value: bool) {
        if Self::writes(field) {
            self.plain(field, if value { "true" } else { "false" });
        } else if !field.name().starts_with("log.") {
            self.delegate(|v| v.record_bool(field, value));
        }
    }

    fn record_f64(&mut self, field: &Field, value: f64) {
        if !field.name().starts_with("log.") {
            self.delegate(|v| v.record_f64(field, value));
        }
    }

    fn record_error(&mut self, field: &Field, value: &(dyn std::error::Error + 'static)) {
        if !field.name().starts_with("log.") {
            self.delegate(|v| v.record_error(field, value));
        }
    }

    fn record_debug(&mut self, field: &Field, value: &dyn fmt::Debug) {
        if field.name() == "message" {
            self.message(value);
        } else if !field.name().starts_with("log.") {
            self.delegate(|v| v.record_debug(field, value));
        }
    }
}

/// A writer that escapes the control characters a terminal could act on, exactly as the
/// default format does for messages: ESC, BEL, BS, FF and DEL as `\xNN`, the C1 controls
/// U+0080–U+009F as `\u{NN}`. Text without them, the usual case, is written as it is.
struct Sanitizing<'a, 'w>(&'a mut Writer<'w>);

impl fmt::Write for Sanitizing<'_, '_> {
    fn write_str(&mut self, text: &str) -> fmt::Result {
        // Every C1 control is encoded as 0xC2 and a second byte; other characters with that
        // first byte take the careful path too.
        let plain = !text
            .bytes()
            .any(|b| matches!(b, 0x1b | 0x07 | 0x08 | 0x0c | 0x7f | 0xc2));
        if plain {
            return self.0.write_str(text);
        }
        for ch in text.chars() {
            match ch {
                '\x1b' => self.0.write_str("\\x1b")?,
                '\x07' => self.0.write_str("\\x07")?,
                '\x08' => self.0.write_str("\\x08")?,
                '\x0c' => self.0.write_str("\\x0c")?,
                '\x7f' => self.0.write_str("\\x7f")?,
                '\u{80}'..='\u{9f}' => write!(self.0, "\\u{{{:x}}}", u32::from(ch))?,
                _ => self.0.write_char(ch)?,
            }
        }
        Ok(())
    }
}

thread_local! {
    /// The last second this thread wrote, since the epoch, and its date and time of day.
    static SECOND: Cell<(u64, [u8; 19])> = const { Cell::new((u64::MAX, [0; 19])) };
}

/// The time now as the default format writes it (RFC 3339, UTC, microseconds) and a space.
fn write_timestamp(writer: &mut Writer<'_>) -> fmt::Result {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    let secs = now.as_secs();
    let Some(date_time) = SECOND.with(|cached| {
        let (second, text) = cached.get();
        if second == secs {
            return Some(text);
        }
        let text = date_time_text(secs)?;
        cached.set((secs, text));
        Some(text)
    }) else {
        // Past the year 9999: the default format's own code writes it.
        return DefaultTime
            .format_time(writer)
            .and_then(|()| writer.write_char(' '));
    };
    let mut text = [0_u8; 28];
    text[..19].copy_from_slice(&date_time);
    text[19] = b'.';
    put_digits(&mut text[20..26], now.subsec_micros());
    text[26..].copy_from_slice(b"Z ");
    // Every byte is an ASCII digit or punctuation.
    writer.write_str(std::str::from_utf8(&text).map_err(|_| fmt::Error)?)
}

/// `YYYY-MM-DDTHH:MM:SS` of `secs` after the epoch, UTC; `None` past the year 9999.
fn date_time_text(secs: u64) -> Option<[u8; 19]> {
    let days = i64::try_from(secs / 86_400).ok()?;
    let of_day = u32::try_from(secs % 86_400).ok()?;
    let (year, month, day) = civil_from_days(days);
    let year = u32::try_from(year).ok().filter(|&y| y <= 9999)?;
    let mut text = *b"0000-00-00T00:00:00";
    put_digits(&mut text[0..4], year);
    put_digits(&mut text[5..7], month);
    put_digits(&mut text[8..10], day);
    put_digits(&mut text[11..13], of_day / 3600);
    put_digits(&mut text[14..16], of_day / 60 % 60);
    put_digits(&mut text[17..19], of_day % 60);
    Some(text)
}

/// `value`'s last `slot.len()` decimal digits, with leading zeros, into `slot`.
fn put_digits(slot: &mut [u8], mut value: u32) {
    for digit in slot.iter_mut().rev() {
        // A remainder of 10 is under 10: the cast loses nothing.
        *digit = b'0' + (value % 10) as u8;
        value /= 10;
    }
}

/// The proleptic Gregorian date of the `days`-th day after 1970-01-01: Howard Hinnant's
/// `civil_from_days`, over 400-year eras of 146,097 days.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z.rem_euclid(146_097);
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let shifted_month = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * shifted_month + 2) / 5 + 1;
    let month = if shifted_month < 10 {
        shifted_month + 3
    } else {
        shifted_month - 9
    };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    // Day and month are within 1..=31 and 1..=12.
    (year, month as u32, day as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};
    use tracing_subscriber::fmt::format;
    use tracing_subscriber::fmt::MakeWriter;

    #[test]
    fn dates_and_times_of_day_are_those_of_the_calendar() {
        // From Python's `datetime.fromtimestamp(s, timezone.utc)`.
        for (secs, expected) in [
            (0, "1970-01-01T00:00:00"),
            (951_782_400, "2000-02-29T00:00:00"),
            (951_868_799, "2000-02-29T23:59:59"),
            (1_781_356_338, "2026-06-13T13:12:18"),
            (4_102_444_800, "2100-01-01T00:00:00"),
            (253_402_300_799, "9999-12-31T23:59:59"),
        ] {
            let text = date_time_text(secs).expect("a four-digit year");
            assert_eq!(std::str::from_utf8(&text).unwrap(), expected, "{secs}");
        }
        assert!(date_time_text(253_402_300_800).is_none(), "year 10000");
    }

    /// Lines written, shared with the test.
    #[derive(Clone, Default)]
    struct Lines(Arc<Mutex<Vec<u8>>>);

    impl std::io::Write for Lines {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl<'a> MakeWriter<'a> for Lines {
        type Writer = Lines;
        fn make_writer(&'a self) -> Lines {
            self.clone()
        }
    }

    /// The events every line format is checked on.
    fn log_some_events() {
        let error = std::io::Error::other("disk full");
        tracing::info!(
            id = "c1d64dca-8b04-4122-aca3-65d0212103a6",
            method = "GET",
            path = "/couples",
            status = 200_u16,
            latency_us = 70_u64,
            "answered"
        );
        tracing::warn!(
            path = "/a \"quoted\" path\twith\\escapes",
            signed = -3_i64,
            flag = true,
            ratio = 0.5,
            whole = 2.0,
            error = &error as &(dyn std::error::Error + 'static),
            shown = %"display",
            debugged = ?Some(1),
            "a {} message", "formatted"
        );
        tracing::error!(r#type = "raw", "no other field");
        tracing::info!("control characters: bell \x07, escape \x1b[31m, a C1 \u{9b}, é and ü");
        tracing::info!(message = "a message given as a field\x1b", n = 1_u64);
        tracing::info!(first = 1_u64);
        let span = tracing::info_span!("request", id = "abc", n = 3_u64);
        span.in_scope(|| tracing::info!(status = 422_u64, "inside a span"));
    }

    /// What `log_some_events` writes under a subscriber with `event` and `fields`, each line
    /// without its time stamp.
    fn lines_without_time<E, F>(event: E, fields: F) -> Vec<String>
    where
        E: for<'a> FormatEvent<tracing_subscriber::Registry, F> + Send + Sync + 'static,
        F: for<'a> FormatFields<'a> + Send + Sync + 'static,
    {
        let lines = Lines::default();
        let subscriber = tracing_subscriber::fmt()
            .with_writer(lines.clone())
            .with_ansi(false)
            .fmt_fields(fields)
            .event_format(event)
            .finish();
        tracing::subscriber::with_default(subscriber, log_some_events);
        let text = String::from_utf8(lines.0.lock().unwrap().clone()).unwrap();
        text.lines()
            .map(|line| {
                let (time, rest) = line.split_once(' ').unwrap();
                assert_eq!(time.len(), 27, "{time}");
                assert!(time.ends_with('Z') && time.as_bytes()[10] == b'T', "{time}");
                rest.to_string()
            })
            .collect()
    }

    #[test]
    fn lines_are_those_of_the_default_format() {
        let ours = lines_without_time(TextLine::default(), TextFields);
        let default = lines_without_time(
            format::Format::<format::Full>::default(),
            format::DefaultFields::new(),
        );
        assert_eq!(ours.len(), 7);
        assert_eq!(ours, default);
        // The control characters were escaped, by both.
        assert!(
            ours[3].ends_with(r"bell \x07, escape \x1b[31m, a C1 \u{9b}, é and ü"),
            "{}",
            ours[3]
        );
        assert_eq!(
            ours[0],
            " INFO nearimpact::logging::text::tests: answered \
             id=\"c1d64dca-8b04-4122-aca3-65d0212103a6\" method=\"GET\" path=\"/couples\" \
             status=200 latency_us=70"
        );
    }
}
