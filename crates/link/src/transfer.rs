//! The one mission transfer a link runs at a time: an upload, the read-back
//! that verifies it, or a download; what the link task feeds and asks of
//! it, whichever it is.
//!
//! ```text
//!  Upload ──ACCEPTED──► ReadBack ──items equal──► verified
//!     │ (verify off)        └──── differ / silent ──► not verified
//!     └──► done
//!  Download ──► the items
//! ```

use std::time::Instant;

use mavlink::dialects::common::{MISSION_ITEM_INT_DATA, MavMessage, MavMissionType};

use super::download::{self, Download, Step};
use super::mission::{Action, MissionTiming, Upload, UploadError, UploadItem, UploadReport};
use super::telemetry::LinkState;

pub(crate) enum Job {
    Upload {
        upload: Upload,
        /// Read the mission back after ACCEPTED.
        verify: bool,
        /// Item 0 is home, which the vehicle sets itself (ArduPilot).
        skip_home: bool,
    },
    /// The upload was accepted; its mission is being read back.
    ReadBack {
        download: Download,
        sent: Vec<UploadItem>,
        skip_home: bool,
    },
    Download(Download),
}

/// How a transfer ended.
#[derive(Debug)]
pub(crate) enum Ended {
    Upload(Result<UploadReport, UploadError>),
    Read(Result<Vec<MISSION_ITEM_INT_DATA>, UploadError>),
}

pub(crate) struct Running {
    pub id: u64,
    pub job: Job,
}

/// A message to send, and whether the transfer ended.
pub(crate) type Out = (Option<MavMessage>, Option<Ended>);

fn from_step(s: Step) -> Out {
    match s {
        Step::None => (None, None),
        Step::Send(m) => (Some(m), None),
        Step::Done(m, r) => (m, Some(Ended::Read(r))),
    }
}

fn from_action(a: Action) -> Out {
    match a {
        Action::None => (None, None),
        Action::Send(m) => (Some(m), None),
        Action::Done(r) => (None, Some(Ended::Upload(r))),
    }
}

impl Running {
    /// A message from the vehicle, addressed to our system or everyone.
    pub fn feed(&mut self, m: &MavMessage, now: Instant) -> Out {
        match &mut self.job {
            Job::Upload { upload, .. } => from_action(upload.on_message(m, now)),
            Job::ReadBack { download, .. } | Job::Download(download) => from_step(download.on_message(m, now)),
        }
    }

    /// A message from the vehicle addressed to someone else.
    pub fn foreign(&mut self, m: &MavMessage) {
        match &mut self.job {
            Job::Upload { upload, .. } => upload.on_foreign(m),
            Job::ReadBack { download, .. } | Job::Download(download) => download.on_foreign(m),
        }
    }

    pub fn timeout(&mut self, now: Instant) -> Out {
        match &mut self.job {
            Job::Upload { upload, .. } => from_action(upload.on_timeout(now)),
            Job::ReadBack { download, .. } | Job::Download(download) => from_step(download.on_timeout(now)),
        }
    }

    pub fn deadline(&self) -> Instant {
        match &self.job {
            Job::Upload { upload, .. } => upload.deadline(),
            Job::ReadBack { download, .. } | Job::Download(download) => download.deadline(),
        }
    }

    /// The way this transfer ends with `e` (cancelled, the link closed).
    pub fn fail(&self, e: UploadError) -> Ended {
        match self.job {
            Job::Upload { .. } => Ended::Upload(Err(e)),
            _ => Ended::Read(Err(e)),
        }
    }

    /// The upload's progress, for an event: (sent, total).
    pub fn upload_progress(&self) -> Option<(usize, usize)> {
        match &self.job {
            Job::Upload { upload, .. } => Some((upload.items_sent(), upload.count())),
            _ => None,
        }
    }

    /// Copies the progress into the state.
    pub fn sync(&self, s: &mut LinkState) {
        let id = self.id;
        match &self.job {
            Job::Upload { upload, .. } => {
                if let Some(st) = s.upload.as_mut().filter(|st| st.id == id) {
                    st.sent = upload.items_sent();
                    st.resent = upload.resent();
                    st.notes = upload.notes().to_vec();
                }
            }
            Job::ReadBack { download, .. } => {
                if let Some(st) = s.upload.as_mut().filter(|st| st.id == id) {
                    st.read = download.progress().0;
                    st.read_notes = download.notes().to_vec();
                }
            }
            Job::Download(download) => {
                if let Some(st) = s.download.as_mut().filter(|st| st.id == id) {
                    (st.received, st.total) = download.progress();
                    st.resent = download.resent();
                    st.notes = download.notes().to_vec();
                }
            }
        }
    }

    /// What follows the upload's acceptance: the read-back, with the
    /// MISSION_REQUEST_LIST to send; `None` when not asked to verify.
    pub fn read_back(job: Job, own: (u8, u8), timing: MissionTiming, now: Instant) -> Option<(Job, MavMessage)> {
        let Job::Upload {
            upload,
            verify: true,
            skip_home,
        } = job
        else {
            return None;
        };
        let (download, first) = Download::start(upload.mission_type(), own, upload.target(), timing, now);
        let job = Job::ReadBack {
            download,
            sent: upload.items().to_vec(),
            skip_home: skip_home && upload.mission_type() == MavMissionType::MAV_MISSION_TYPE_MISSION,
        };
        Some((job, first))
    }
}

/// The verdict of a read-back: what the vehicle holds against what was sent.
pub(crate) fn verdict(
    sent: &[UploadItem],
    got: Result<Vec<MISSION_ITEM_INT_DATA>, UploadError>,
    skip_home: bool,
) -> Result<(), UploadError> {
    got.and_then(|got| download::compare(sent, &got, skip_home))
}
