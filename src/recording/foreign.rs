//! Records of other writers that this project does not read (a lab's own topic, its
//! metadata record, an attachment's media type and times): kept as they were read and
//! written back unchanged when the recording is rewritten (`fit --save`, the app's save).

use std::collections::BTreeMap;

/// Everything in a recording that another program wrote and this one does not own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Foreign {
    /// Channels on topics this project does not read, with their messages.
    pub channels: Vec<ForeignChannel>,
    /// Metadata records under names this project does not use, in file order.
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    /// The header fields of attachments this project keeps as bytes (by attachment name).
    pub attachments: BTreeMap<String, AttachmentHeader>,
}

/// A channel as its writer declared it, and its messages in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForeignChannel {
    pub topic: String,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
    pub schema: Option<ForeignSchema>,
    pub messages: Vec<ForeignMessage>,
}

/// A channel's schema record: name, encoding and data as written.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForeignSchema {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// One message of a foreign channel, with the header fields its writer gave it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForeignMessage {
    /// [ns]
    pub log_time: u64,
    /// [ns]
    pub publish_time: u64,
    pub sequence: u32,
    pub data: Vec<u8>,
}

/// An attachment's fields besides its name and bytes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AttachmentHeader {
    pub media_type: String,
    /// [ns]
    pub log_time: u64,
    /// [ns]
    pub create_time: u64,
}

impl Foreign {
    /// Whether there is nothing foreign.
    pub fn is_empty(&self) -> bool {
        self.channels.is_empty() && self.metadata.is_empty() && self.attachments.is_empty()
    }

    /// The number of foreign messages.
    pub fn message_count(&self) -> usize {
        self.channels.iter().map(|c| c.messages.len()).sum()
    }

    /// Only the messages logged in `[t0, t1)` [ns].
    pub fn keep_window(&mut self, t0: u64, t1: u64) {
        for channel in &mut self.channels {
            channel.messages.retain(|m| (t0..t1).contains(&m.log_time));
        }
    }
}
