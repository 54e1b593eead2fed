//! The turntable's motor controller speaks grbl 1.1: pure bytes here, no port. Lines in
//! (`ok`, `error:N`, `ALARM:N`, `<State|MPos:…|FS:…>` status reports, the start-up banner,
//! `[MSG:…]` feedback) are parsed; G-code lines out are counted against grbl's 128-byte receive
//! buffer (its documented character-counting flow control); real-time commands (`?` status,
//! `!` feed hold, `~` resume, Ctrl-X soft reset) are single bytes outside that count. The table
//! is grbl's X axis, in degrees.

use std::collections::VecDeque;

/// grbl's serial receive buffer (bytes).
pub const RX_BUFFER: usize = 128;
/// Longest line kept before it counts as garbage.
const MAX_LINE: usize = 256;

pub const STATUS_QUERY: u8 = b'?';
pub const FEED_HOLD: u8 = b'!';
pub const CYCLE_START: u8 = b'~';
pub const SOFT_RESET: u8 = 0x18;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MachineState {
    Idle,
    Run,
    Hold,
    Jog,
    Alarm,
    Door,
    Check,
    Home,
    Sleep,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Status {
    pub state: MachineState,
    /// Hold:0/1, Door:0–3.
    pub substate: Option<u8>,
    /// Machine position; the table's angle is x (degrees).
    pub mpos: Option<[f64; 3]>,
    pub wpos: Option<[f64; 3]>,
    /// Feed and spindle speed.
    pub feed: Option<f64>,
    /// Planner blocks and RX bytes free (`Bf:`).
    pub buffer: Option<(u32, u32)>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Response {
    Ok,
    Error(u8),
    Alarm(u8),
    Status(Status),
    /// `Grbl 1.1h ['$' for help]`: the controller (re)started.
    Banner(String),
    /// `[MSG:…]`, `[GC:…]` and other bracketed feedback.
    Feedback(String),
    /// Anything else (setting listings, noise): kept as text, never fatal.
    Other(String),
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GrblError {
    #[error("a G-code line of {0} bytes does not fit grbl's {RX_BUFFER}-byte buffer")]
    LineTooLong(usize),
    #[error("a G-code line may not contain a line break or a real-time command byte")]
    BadLine,
}

fn parse_axes(s: &str) -> Option<[f64; 3]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse().ok())
        .collect::<Option<_>>()?;
    (v.len() >= 3).then(|| [v[0], v[1], v[2]])
}

fn parse_status(body: &str) -> Option<Status> {
    let mut fields = body.split('|');
    let state_field = fields.next()?;
    let (name, sub) = match state_field.split_once(':') {
        Some((n, s)) => (n, Some(s.parse().ok()?)),
        None => (state_field, None),
    };
    let state = match name {
        "Idle" => MachineState::Idle,
        "Run" => MachineState::Run,
        "Hold" => MachineState::Hold,
        "Jog" => MachineState::Jog,
        "Alarm" => MachineState::Alarm,
        "Door" => MachineState::Door,
        "Check" => MachineState::Check,
        "Home" => MachineState::Home,
        "Sleep" => MachineState::Sleep,
        _ => return None,
    };
    let mut st = Status {
        state,
        substate: sub,
        mpos: None,
        wpos: None,
        feed: None,
        buffer: None,
    };
    for f in fields {
        let Some((k, v)) = f.split_once(':') else {
            continue;
        };
        match k {
            "MPos" => st.mpos = Some(parse_axes(v)?),
            "WPos" => st.wpos = Some(parse_axes(v)?),
            "FS" | "F" => st.feed = v.split(',').next().and_then(|x| x.parse().ok()),
            "Bf" => {
                let (a, b) = v.split_once(',')?;
                st.buffer = Some((a.parse().ok()?, b.parse().ok()?));
            }
            _ => {}
        }
    }
    Some(st)
}

/// One line from the controller (without its line ending).
pub fn parse_line(line: &str) -> Response {
    let line = line.trim();
    if line == "ok" {
        return Response::Ok;
    }
    if let Some(n) = line.strip_prefix("error:").and_then(|n| n.parse().ok()) {
        return Response::Error(n);
    }
    if let Some(n) = line.strip_prefix("ALARM:").and_then(|n| n.parse().ok()) {
        return Response::Alarm(n);
    }
    if let Some(body) = line.strip_prefix('<').and_then(|l| l.strip_suffix('>'))
        && let Some(st) = parse_status(body)
    {
        return Response::Status(st);
    }
    if let Some(rest) = line.strip_prefix("Grbl ") {
        let version = rest.split_whitespace().next().unwrap_or("").to_string();
        return Response::Banner(version);
    }
    if line.starts_with('[') && line.ends_with(']') {
        return Response::Feedback(line[1..line.len() - 1].to_string());
    }
    Response::Other(line.to_string())
}

/// Splits the byte stream into lines; bytes that are not text, or lines longer than any grbl
/// line, are dropped and counted as garbage.
#[derive(Default)]
pub struct LineReader {
    buf: Vec<u8>,
    pub garbage_bytes: usize,
}

impl LineReader {
    pub fn push(&mut self, bytes: &[u8]) -> Vec<String> {
        let mut out = Vec::new();
        for &b in bytes {
            match b {
                b'\n' => {
                    let line = String::from_utf8_lossy(&self.buf)
                        .trim_end_matches('\r')
                        .to_string();
                    self.buf.clear();
                    if !line.trim().is_empty() {
                        out.push(line);
                    }
                }
                0x20..=0x7e | b'\r' | b'\t' => {
                    if self.buf.len() >= MAX_LINE {
                        self.garbage_bytes += self.buf.len();
                        self.buf.clear();
                    }
                    self.buf.push(b);
                }
                _ => self.garbage_bytes += 1,
            }
        }
        out
    }
}

/// Character counting: lines sent but not yet answered may fill grbl's buffer, no more.
#[derive(Default)]
pub struct Sender {
    in_flight: VecDeque<usize>,
}

impl Sender {
    /// Bytes grbl has received but not yet answered.
    pub fn pending(&self) -> usize {
        self.in_flight.iter().sum()
    }
    pub fn unanswered(&self) -> usize {
        self.in_flight.len()
    }
    /// The bytes to send for `gcode` (with its newline), if it fits now.
    pub fn try_send(&mut self, gcode: &str) -> Result<Option<Vec<u8>>, GrblError> {
        if gcode.bytes().any(|b| {
            matches!(
                b,
                b'\n' | b'\r' | STATUS_QUERY | FEED_HOLD | CYCLE_START | SOFT_RESET
            )
        }) {
            return Err(GrblError::BadLine);
        }
        let len = gcode.len() + 1;
        if len > RX_BUFFER {
            return Err(GrblError::LineTooLong(len));
        }
        if self.pending() + len > RX_BUFFER {
            return Ok(None);
        }
        self.in_flight.push_back(len);
        let mut bytes = gcode.as_bytes().to_vec();
        bytes.push(b'\n');
        Ok(Some(bytes))
    }
    /// An `ok` or `error:N` answers the oldest line.
    pub fn answered(&mut self) -> bool {
        self.in_flight.pop_front().is_some()
    }
    /// After a soft reset grbl's buffer is empty.
    pub fn reset(&mut self) {
        self.in_flight.clear();
    }
}

/// What an `error:N` means, for a curator (grbl 1.1's list, the ones a turntable meets).
pub fn error_text(n: u8) -> &'static str {
    match n {
        1 => "a command had no letter",
        2 => "a number was missing or malformed",
        3 => "a $ command the controller does not know",
        8 => "the controller is not idle (it is moving or alarmed)",
        9 => "the controller is locked in an alarm; home it or unlock it first",
        15 => "the move goes beyond the table's soft limits",
        20 => "an unsupported G-code command",
        22 => "no feed rate was set",
        _ => "the controller refused a command",
    }
}

/// What an `ALARM:N` means.
pub fn alarm_text(n: u8) -> &'static str {
    match n {
        1 => "a hard limit switch was hit",
        2 => "a move would pass the soft limits",
        3 => "the controller was reset while moving; the position is lost",
        4 | 5 | 8 | 9 => "homing failed: the table's home switch was not found",
        6 => "homing was stopped by a reset",
        7 => "homing was stopped by the safety door",
        _ => "the controller raised an alarm",
    }
}

/// A relative turn of the table by `degrees` at `deg_per_min`.
/// A zero dwell: grbl answers it once all motion queued before it has finished.
pub const SYNC: &str = "G4 P0";

pub fn turn(degrees: f64, deg_per_min: f64) -> String {
    format!("G91 G1 X{degrees:.3} F{deg_per_min:.0}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_of_line_is_parsed() {
        assert_eq!(parse_line("ok"), Response::Ok);
        assert_eq!(parse_line("ok\r"), Response::Ok);
        for n in 1..=38u8 {
            assert_eq!(parse_line(&format!("error:{n}")), Response::Error(n));
        }
        for n in 1..=10u8 {
            assert_eq!(parse_line(&format!("ALARM:{n}")), Response::Alarm(n));
        }
        assert_eq!(
            parse_line("Grbl 1.1h ['$' for help]"),
            Response::Banner("1.1h".into())
        );
        assert_eq!(
            parse_line("[MSG:'$H'|'$X' to unlock]"),
            Response::Feedback("MSG:'$H'|'$X' to unlock".into())
        );
        let Response::Status(s) = parse_line("<Idle|MPos:90.000,0.000,0.000|FS:0,0>") else {
            panic!()
        };
        assert_eq!(s.state, MachineState::Idle);
        assert_eq!(s.mpos, Some([90.0, 0.0, 0.0]));
        assert_eq!(s.feed, Some(0.0));
        let Response::Status(s) =
            parse_line("<Hold:1|WPos:-12.5,0,0|Bf:15,127|FS:360,0|WCO:0,0,0>")
        else {
            panic!()
        };
        assert_eq!((s.state, s.substate), (MachineState::Hold, Some(1)));
        assert_eq!(s.wpos, Some([-12.5, 0.0, 0.0]));
        assert_eq!(s.buffer, Some((15, 127)));
        for state in ["Run", "Jog", "Alarm", "Door:2", "Check", "Home", "Sleep"] {
            assert!(matches!(
                parse_line(&format!("<{state}|MPos:0,0,0>")),
                Response::Status(_)
            ));
        }
        // Malformed reports and noise are kept as text, never a panic.
        for junk in [
            "<Idle|MPos:a,b,c>",
            "<Flying|MPos:0,0,0>",
            "error:x",
            "$130=360.000",
            "<>",
        ] {
            assert!(matches!(parse_line(junk), Response::Other(_)), "{junk}");
        }
    }

    #[test]
    fn the_line_reader_splits_at_newlines_and_drops_garbage() {
        let mut r = LineReader::default();
        assert!(r.push(b"o").is_empty());
        assert_eq!(
            r.push(b"k\r\nerror:9\r\n\r\n<Idle|MPos:1,0,0>\n"),
            vec!["ok", "error:9", "<Idle|MPos:1,0,0>"]
        );
        assert_eq!(r.push(&[0xff, 0x00, b'o', b'k', b'\n']), vec!["ok"]);
        assert_eq!(r.garbage_bytes, 2);
        let long = vec![b'x'; 1000];
        r.push(&long);
        assert_eq!(r.push(b"\nok\n").len(), 2);
        assert!(r.garbage_bytes >= 512);
    }

    /// Character counting never lets more than 128 unanswered bytes be in grbl's buffer.
    #[test]
    fn flow_control_keeps_within_the_buffer() {
        let mut s = Sender::default();
        let line = turn(10.0, 360.0);
        let mut sent = 0;
        while let Some(bytes) = s.try_send(&line).unwrap() {
            sent += 1;
            assert_eq!(bytes.last(), Some(&b'\n'));
            assert!(s.pending() <= RX_BUFFER);
        }
        assert_eq!(sent, RX_BUFFER / (line.len() + 1));
        assert!(s.answered());
        assert!(s.try_send(&line).unwrap().is_some(), "an ok frees room");
        s.reset();
        assert_eq!(s.pending(), 0);
        assert_eq!(
            s.try_send(&"G1".repeat(100)),
            Err(GrblError::LineTooLong(201))
        );
        assert_eq!(s.try_send("G1 X1\nG1 X2"), Err(GrblError::BadLine));
        assert_eq!(s.try_send("G1 X1 !"), Err(GrblError::BadLine));
    }

    #[test]
    fn codes_read_as_advice() {
        assert!(error_text(9).contains("alarm"));
        assert!(alarm_text(1).contains("limit"));
        assert_eq!(turn(10.0, 360.0), "G91 G1 X10.000 F360");
    }
}
