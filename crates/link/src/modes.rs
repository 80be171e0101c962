//! Words for what a HEARTBEAT says: vehicle type, autopilot, flight mode,
//! system state. ArduPilot's and PX4's custom modes as their ground stations
//! name them; anything else is shown by number.

use mavlink::dialects::common::{MavAutopilot, MavModeFlag, MavState, MavType};

/// The vehicle type in words.
pub fn vehicle_kind(t: MavType) -> &'static str {
    use MavType::*;
    match t {
        MAV_TYPE_FIXED_WING => "fixed wing",
        MAV_TYPE_QUADROTOR => "quadrotor",
        MAV_TYPE_HEXAROTOR => "hexarotor",
        MAV_TYPE_OCTOROTOR => "octorotor",
        MAV_TYPE_TRICOPTER => "tricopter",
        MAV_TYPE_COAXIAL => "coaxial",
        MAV_TYPE_HELICOPTER => "helicopter",
        MAV_TYPE_AIRSHIP => "airship",
        MAV_TYPE_FREE_BALLOON => "balloon",
        MAV_TYPE_GROUND_ROVER => "rover",
        MAV_TYPE_SURFACE_BOAT => "boat",
        MAV_TYPE_SUBMARINE => "submarine",
        MAV_TYPE_VTOL_TAILSITTER_DUOROTOR
        | MAV_TYPE_VTOL_TAILSITTER_QUADROTOR
        | MAV_TYPE_VTOL_TILTROTOR
        | MAV_TYPE_VTOL_FIXEDROTOR
        | MAV_TYPE_VTOL_TAILSITTER
        | MAV_TYPE_VTOL_TILTWING => "VTOL",
        MAV_TYPE_GCS => "ground station",
        _ => "vehicle",
    }
}

/// Which flight stack, as far as the link cares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Autopilot {
    ArduPilot,
    Px4,
    Other(u8),
}

impl Autopilot {
    pub fn from_mav(a: MavAutopilot) -> Autopilot {
        match a {
            MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA => Autopilot::ArduPilot,
            MavAutopilot::MAV_AUTOPILOT_PX4 => Autopilot::Px4,
            other => Autopilot::Other(other as u8),
        }
    }

    pub fn name(self) -> String {
        match self {
            Autopilot::ArduPilot => "ArduPilot".into(),
            Autopilot::Px4 => "PX4".into(),
            Autopilot::Other(n) => format!("autopilot {n}"),
        }
    }
}

/// The flight mode in words.
pub fn mode_name(autopilot: Autopilot, t: MavType, base: MavModeFlag, custom: u32) -> String {
    if !base.contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) {
        return if base.contains(MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED) {
            "AUTO".into()
        } else if base.contains(MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED) {
            "GUIDED".into()
        } else if base.contains(MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED) {
            "MANUAL".into()
        } else {
            "none".into()
        };
    }
    let known = match autopilot {
        Autopilot::ArduPilot => match vehicle_kind(t) {
            "fixed wing" | "VTOL" => ardupilot_plane(custom),
            "quadrotor" | "hexarotor" | "octorotor" | "tricopter" | "coaxial" | "helicopter" => {
                ardupilot_copter(custom)
            }
            "rover" | "boat" => ardupilot_rover(custom),
            _ => None,
        },
        Autopilot::Px4 => px4(custom),
        Autopilot::Other(_) => None,
    };
    known.map(str::to_string).unwrap_or_else(|| format!("mode {custom}"))
}

fn ardupilot_plane(m: u32) -> Option<&'static str> {
    Some(match m {
        0 => "MANUAL",
        1 => "CIRCLE",
        2 => "STABILIZE",
        3 => "TRAINING",
        4 => "ACRO",
        5 => "FBWA",
        6 => "FBWB",
        7 => "CRUISE",
        8 => "AUTOTUNE",
        10 => "AUTO",
        11 => "RTL",
        12 => "LOITER",
        13 => "TAKEOFF",
        14 => "AVOID_ADSB",
        15 => "GUIDED",
        17 => "QSTABILIZE",
        18 => "QHOVER",
        19 => "QLOITER",
        20 => "QLAND",
        21 => "QRTL",
        22 => "QAUTOTUNE",
        23 => "QACRO",
        24 => "THERMAL",
        _ => return None,
    })
}

fn ardupilot_copter(m: u32) -> Option<&'static str> {
    Some(match m {
        0 => "STABILIZE",
        1 => "ACRO",
        2 => "ALT_HOLD",
        3 => "AUTO",
        4 => "GUIDED",
        5 => "LOITER",
        6 => "RTL",
        7 => "CIRCLE",
        9 => "LAND",
        11 => "DRIFT",
        13 => "SPORT",
        14 => "FLIP",
        15 => "AUTOTUNE",
        16 => "POSHOLD",
        17 => "BRAKE",
        18 => "THROW",
        19 => "AVOID_ADSB",
        20 => "GUIDED_NOGPS",
        21 => "SMART_RTL",
        _ => return None,
    })
}

fn ardupilot_rover(m: u32) -> Option<&'static str> {
    Some(match m {
        0 => "MANUAL",
        1 => "ACRO",
        3 => "STEERING",
        4 => "HOLD",
        5 => "LOITER",
        10 => "AUTO",
        11 => "RTL",
        12 => "SMART_RTL",
        15 => "GUIDED",
        _ => return None,
    })
}

fn px4(custom: u32) -> Option<&'static str> {
    let main = (custom >> 16) & 0xff;
    let sub = (custom >> 24) & 0xff;
    Some(match (main, sub) {
        (1, _) => "MANUAL",
        (2, _) => "ALTCTL",
        (3, _) => "POSCTL",
        (4, 1) => "AUTO.READY",
        (4, 2) => "AUTO.TAKEOFF",
        (4, 3) => "AUTO.LOITER",
        (4, 4) => "AUTO.MISSION",
        (4, 5) => "AUTO.RTL",
        (4, 6) => "AUTO.LAND",
        (4, 8) => "AUTO.FOLLOW_TARGET",
        (4, 9) => "AUTO.PRECLAND",
        (4, _) => "AUTO",
        (5, _) => "ACRO",
        (6, _) => "OFFBOARD",
        (7, _) => "STABILIZED",
        _ => return None,
    })
}

/// MAV_STATE in words.
pub fn state_name(s: MavState) -> &'static str {
    use MavState::*;
    match s {
        MAV_STATE_UNINIT => "uninitialised",
        MAV_STATE_BOOT => "booting",
        MAV_STATE_CALIBRATING => "calibrating",
        MAV_STATE_STANDBY => "standby",
        MAV_STATE_ACTIVE => "active",
        MAV_STATE_CRITICAL => "critical",
        MAV_STATE_EMERGENCY => "emergency",
        MAV_STATE_POWEROFF => "power off",
        MAV_STATE_FLIGHT_TERMINATION => "flight termination",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_in_words() {
        let custom = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
        assert_eq!(
            mode_name(Autopilot::ArduPilot, MavType::MAV_TYPE_FIXED_WING, custom, 10),
            "AUTO"
        );
        assert_eq!(
            mode_name(Autopilot::ArduPilot, MavType::MAV_TYPE_QUADROTOR, custom, 5),
            "LOITER"
        );
        let px4_mission = (4 << 16) | (4 << 24);
        assert_eq!(
            mode_name(Autopilot::Px4, MavType::MAV_TYPE_FIXED_WING, custom, px4_mission),
            "AUTO.MISSION"
        );
        assert_eq!(
            mode_name(Autopilot::Other(0), MavType::MAV_TYPE_GENERIC, custom, 77),
            "mode 77"
        );
        assert_eq!(
            mode_name(
                Autopilot::Other(0),
                MavType::MAV_TYPE_GENERIC,
                MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED,
                0
            ),
            "AUTO"
        );
    }
}
