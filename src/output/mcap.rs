//! `run.mcap`: the time histories as JSON messages, each channel with a JSON schema, in
//! zstd-compressed chunks. Log and publish times are simulated time in nanoseconds, counted over
//! the whole recording. The resolved scenario is an attachment (`scenario.resolved.toml`) and
//! the run's identity a metadata record (`cagewear`).
//!
//! Channels: `/ball/NN` (one a ball), `/cage`, `/pockets`, `/land`, `/wear_rates`, `/power`
//! (one message a recorded sample, [`super::frames`]) and `/epoch` (one a wear epoch, the
//! record of `summary.json`).
//!
//! The current chunk is closed at every [`McapFile::flush`] (the end of each epoch), so a run
//! killed later loses nothing before it: [`McapFile::resume`] copies the complete messages of an
//! earlier, unfinished file into a new one and goes on from there.

use super::frames::Frame;
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The channel of the wear epochs' records: one message at the end of each epoch, after its
/// samples, and the resume's cut ([`McapFile::resume`]).
pub const EPOCH_TOPIC: &str = "/epoch";

#[derive(Debug, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct McapError {
    pub path: String,
    pub reason: String,
}

pub struct McapFile {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    /// Channel id and next sequence number by topic.
    channels: BTreeMap<String, (u16, u32)>,
}

/// JSON numbers to single precision: the shortest text that reads back as the same `f32`
/// (about 7 significant figures, plenty for time histories, and half the file of full
/// precision). Exponent form outside `[1e-4, 1e7)`, so tiny wear rates stay short.
struct SinglePrecision;

impl serde_json::ser::Formatter for SinglePrecision {
    fn write_f64<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        value: f64,
    ) -> std::io::Result<()> {
        let v = value as f32;
        let a = v.abs();
        if v == 0.0 || (1e-4..1e7).contains(&a) {
            write!(w, "{v}")
        } else {
            write!(w, "{v:e}")
        }
    }
}

/// Nanoseconds of simulated time (the MCAP clock).
fn nanos(time_s: f64) -> u64 {
    (time_s.max(0.0) * 1e9).round() as u64
}

impl McapFile {
    /// A new file at `path` holding the scenario as an attachment.
    pub fn create(
        path: &Path,
        scenario_name: &str,
        scenario_toml: &str,
    ) -> Result<Self, McapError> {
        let err = |e: &dyn std::fmt::Display| McapError {
            path: path.display().to_string(),
            reason: e.to_string(),
        };
        let file = File::create(path).map_err(|e| err(&e))?;
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("cagewear ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|e| err(&e))?;
        let mut me = Self {
            path: path.to_path_buf(),
            writer,
            channels: BTreeMap::new(),
        };
        me.writer
            .attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: "scenario.resolved.toml".into(),
                media_type: "application/toml".into(),
                data: std::borrow::Cow::Borrowed(scenario_toml.as_bytes()),
            })
            .map_err(|e| me.error(&e))?;
        me.writer
            .write_metadata(&mcap::records::Metadata {
                name: "cagewear".into(),
                metadata: BTreeMap::from([
                    ("scenario".to_string(), scenario_name.to_string()),
                    ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
                    (
                        "time".to_string(),
                        "log time = simulated time in ns, over all epochs".to_string(),
                    ),
                ]),
            })
            .map_err(|e| me.error(&e))?;
        Ok(me)
    }

    /// A new file at `path` that starts with the messages of the unfinished file there (moved
    /// aside to `path.partial` first and removed once copied) up to and including its
    /// `epochs`-th message on [`EPOCH_TOPIC`], in the order written; the messages of an epoch
    /// that was cut short, or finished but not checkpointed, are dropped. The cut is by the
    /// epochs' records, not by time: the first sample of an epoch is logged at the time its
    /// predecessor's last was, and a cut by time kept it twice.
    pub fn resume(
        path: &Path,
        scenario_name: &str,
        scenario_toml: &str,
        epochs: usize,
    ) -> Result<Self, McapError> {
        let old = path.with_extension("mcap.partial");
        let moved = path.exists();
        if moved {
            std::fs::rename(path, &old).map_err(|e| McapError {
                path: path.display().to_string(),
                reason: format!("cannot move aside for the resume: {e}"),
            })?;
        }
        let mut me = Self::create(path, scenario_name, scenario_toml)?;
        if !moved {
            return Ok(me);
        }
        let bytes = std::fs::read(&old).map_err(|e| McapError {
            path: old.display().to_string(),
            reason: e.to_string(),
        })?;
        let options = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
        if let Ok(stream) = mcap::MessageStream::new_with_options(&bytes, options) {
            // A killed run's file ends in a cut record: copy up to the first unreadable one.
            let mut epochs_copied = 0;
            for message in stream.map_while(Result::ok) {
                if epochs_copied == epochs {
                    break;
                }
                let Some(schema) = message.channel.schema.as_ref() else {
                    continue;
                };
                let id = me.channel(&message.channel.topic, &schema.name, &schema.data)?;
                me.write_raw(&message.channel.topic, id, message.log_time, &message.data)?;
                if message.channel.topic == EPOCH_TOPIC {
                    epochs_copied += 1;
                }
            }
        }
        me.writer.flush().map_err(|e| me.error(&e))?;
        std::fs::remove_file(&old).map_err(|e| McapError {
            path: old.display().to_string(),
            reason: e.to_string(),
        })?;
        Ok(me)
    }

    fn error(&self, e: &dyn std::fmt::Display) -> McapError {
        McapError {
            path: self.path.display().to_string(),
            reason: e.to_string(),
        }
    }

    /// The channel of `topic`, added (with its schema) on first use.
    fn channel(&mut self, topic: &str, schema_name: &str, schema: &[u8]) -> Result<u16, McapError> {
        if let Some((id, _)) = self.channels.get(topic) {
            return Ok(*id);
        }
        let schema_id = self
            .writer
            .add_schema(schema_name, "jsonschema", schema)
            .map_err(|e| self.error(&e))?;
        let id = self
            .writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(|e| self.error(&e))?;
        self.channels.insert(topic.to_string(), (id, 0));
        Ok(id)
    }

    fn write_raw(&mut self, topic: &str, id: u16, time: u64, data: &[u8]) -> Result<(), McapError> {
        let entry = self.channels.get_mut(topic).expect("channel added first");
        let sequence = entry.1;
        entry.1 += 1;
        self.writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: id,
                    sequence,
                    log_time: time,
                    publish_time: time,
                },
                data,
            )
            .map_err(|e| self.error(&e))
    }

    /// One message on `topic` at simulated time `time_s`.
    pub fn write<T: Serialize + JsonSchema>(
        &mut self,
        topic: &str,
        time_s: f64,
        message: &T,
    ) -> Result<(), McapError> {
        let id = match self.channels.get(topic) {
            Some((id, _)) => *id,
            None => {
                let schema =
                    serde_json::to_vec(&schemars::schema_for!(T)).map_err(|e| self.error(&e))?;
                self.channel(topic, &T::schema_name(), &schema)?
            }
        };
        let mut data = Vec::with_capacity(256);
        message
            .serialize(&mut serde_json::Serializer::with_formatter(
                &mut data,
                SinglePrecision,
            ))
            .map_err(|e| self.error(&e))?;
        self.write_raw(topic, id, nanos(time_s), &data)
    }

    /// The messages of one sample.
    pub fn write_frame(&mut self, f: &Frame) -> Result<(), McapError> {
        for b in &f.balls {
            self.write(&format!("/ball/{:02}", b.ball), f.time_s, b)?;
        }
        self.write("/cage", f.time_s, &f.cage)?;
        self.write("/pockets", f.time_s, &f.pockets)?;
        self.write("/land", f.time_s, &f.land)?;
        self.write("/wear_rates", f.time_s, &f.wear_rates)?;
        self.write("/power", f.time_s, &f.power)
    }

    /// Close the current chunk, so everything so far is complete on disk.
    pub fn flush(&mut self) -> Result<(), McapError> {
        self.writer.flush().map_err(|e| self.error(&e))
    }

    /// Write the summary and footer; the file is then complete.
    pub fn finish(mut self) -> Result<(), McapError> {
        self.writer.finish().map_err(|e| self.error(&e))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, JsonSchema)]
    struct Probe {
        value_m: f64,
    }

    /// Numbers are written as the shortest text of their `f32`, which JSON reads back to
    /// within single-precision rounding (relative 6e-8), tiny and huge ones in exponent form.
    #[test]
    fn single_precision_json() {
        let text = |v: f64| {
            let mut out = Vec::new();
            v.serialize(&mut serde_json::Serializer::with_formatter(
                &mut out,
                SinglePrecision,
            ))
            .unwrap();
            String::from_utf8(out).unwrap()
        };
        assert_eq!(text(0.1), "0.1");
        assert_eq!(text(161.97221234), "161.97221");
        assert_eq!(text(3.2061e-11), "3.2061e-11");
        assert_eq!(text(0.0), "0");
        assert_eq!(text(f64::NAN), "null");
        for v in [1.234567891e-13, 0.017512345678, 63500.123456, -2.5e9] {
            let back: f64 = serde_json::from_str(&text(v)).unwrap();
            assert!(((back - v) / v).abs() < 6e-8, "{v} -> {back}");
        }
    }

    /// Two epochs written (each its samples, then its record on `/epoch`; the second epoch's
    /// first sample at the time of the first's last), a third begun, the file cut short after
    /// a flush (as a killed run leaves it), and resumed after the first epoch: the resumed file
    /// holds exactly the first epoch's messages, in the order written, with their schema, and
    /// the scenario attachment; the second's first sample, logged at the same time as the
    /// first's last, is not kept.
    #[test]
    fn resume_keeps_the_messages_of_the_epochs_kept() {
        let dir = std::env::temp_dir().join(format!("cagewear-mcap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.mcap");
        let mut f = McapFile::create(&path, "probe", "name = 'probe'").unwrap();
        for (epoch, range) in [(1.0, 0..5), (2.0, 4..9)] {
            for k in range {
                f.write("/probe", k as f64 * 0.1, &Probe { value_m: k as f64 })
                    .unwrap();
            }
            f.write(EPOCH_TOPIC, epoch * 0.4, &Probe { value_m: -epoch })
                .unwrap();
            f.flush().unwrap();
        }
        f.write("/probe", 0.8, &Probe { value_m: 99.0 }).unwrap();
        f.flush().unwrap();
        // Killed: no summary or footer (the writer never finishes), and the last chunk cut.
        std::mem::forget(f);
        let mut bytes = std::fs::read(&path).unwrap();
        bytes.truncate(bytes.len() - 7);
        std::fs::write(&path, &bytes).unwrap();

        let f = McapFile::resume(&path, "probe", "name = 'probe'", 1).unwrap();
        f.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let values: Vec<f64> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                assert_eq!(m.channel.schema.as_ref().unwrap().encoding, "jsonschema");
                serde_json::from_slice::<serde_json::Value>(&m.data).unwrap()["value_m"]
                    .as_f64()
                    .unwrap()
            })
            .collect();
        // In the order they were written, through the first epoch's record.
        assert_eq!(values, vec![0.0, 1.0, 2.0, 3.0, 4.0, -1.0]);
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.attachment_indexes.len(), 1);
        assert!(!path.with_extension("mcap.partial").exists());
        std::fs::remove_dir_all(&dir).ok();
    }
}
