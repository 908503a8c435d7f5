//! The FMI 2.0 C interface (`fmi2Functions.h`), Model Exchange and
//! Co-Simulation, over [`Instance`].
//!
//! Statuses: `fmi2OK` 0, `fmi2Warning` 1, `fmi2Discard` 2, `fmi2Error` 3,
//! `fmi2Fatal` 4. Every refused call is logged through the importer's
//! `logger` (category `logStatusError`) and returns `fmi2Error`; a null
//! instance returns `fmi2Error` unlogged (there is no logger to use).
//! Messages reach the logger with `%` doubled, since the logger takes a
//! printf format.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::ffi::{guard, resources_from_uri, slice, slice_mut, text};
use crate::instance::{Fault, Instance, Kind, Mode, Outcome};
use std::ffi::{CString, c_char, c_int, c_uint, c_void};

type Status = c_int;
const OK: Status = 0;
const DISCARD: Status = 2;
const ERROR: Status = 3;

/// `fmi2CallbackLogger` (a printf-style variadic function).
pub type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    /// `logger`.
    pub logger: Option<Logger>,
    /// `allocateMemory` (not used: the library allocates for itself).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory` (not used).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (not used: steps are synchronous).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    /// `componentEnvironment`.
    pub component_environment: *mut c_void,
}

/// `fmi2EventInfo`.
#[repr(C)]
pub struct EventInfo {
    /// `newDiscreteStatesNeeded`.
    pub new_discrete_states_needed: c_int,
    /// `terminateSimulation`.
    pub terminate_simulation: c_int,
    /// `nominalsOfContinuousStatesChanged`.
    pub nominals_changed: c_int,
    /// `valuesOfContinuousStatesChanged`.
    pub values_changed: c_int,
    /// `nextEventTimeDefined`.
    pub next_event_time_defined: c_int,
    /// `nextEventTime`.
    pub next_event_time: f64,
}

struct Component {
    inst: Instance,
    logger: Option<Logger>,
    env: *mut c_void,
    name: CString,
}

fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

fn log_to(logger: Option<Logger>, env: *mut c_void, name: &CString, status: Status, category: &str, msg: &str) {
    if let Some(l) = logger {
        let (cat, m) = (c_text(category), c_text(&msg.replace('%', "%%")));
        // SAFETY: the importer's logger with NUL-terminated strings.
        unsafe { l(env, name.as_ptr(), status, cat.as_ptr(), m.as_ptr()) }
    }
}

impl Component {
    fn log(&self, status: Status, category: &str, msg: &str) {
        log_to(self.logger, self.env, &self.name, status, category, msg);
    }
}

/// Runs `f` on the instance behind `c`, turning a fault or a panic into a
/// logged `fmi2Error`.
unsafe fn call(c: *mut c_void, f: impl FnOnce(&mut Component) -> Outcome) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null component is one fmi2Instantiate returned.
    let comp = unsafe { &mut *(c as *mut Component) };
    let (logger, env, name) = (comp.logger, comp.env, comp.name.clone());
    guard(
        ERROR,
        |m| log_to(logger, env, &name, ERROR, "logStatusError", m),
        || match f(comp) {
            Ok(()) => OK,
            Err(Fault(msg)) => {
                comp.log(ERROR, "logStatusError", &msg);
                ERROR
            }
        },
    )
}

fn bad_pointer(func: &str) -> Fault {
    Fault(format!("{func}: a null pointer where values were expected"))
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    on: c_int,
    _n: usize,
    _cats: *const *const c_char,
) -> Status {
    unsafe {
        call(c, |k| {
            k.inst.logging = on != 0;
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    name: *const c_char,
    kind: c_int,
    guid: *const c_char,
    resources: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    // SAFETY: the importer passes NUL-terminated strings and its callbacks.
    let (name, guid, resources) = unsafe { (text(name), text(guid), text(resources)) };
    let (logger, env) = if functions.is_null() {
        (None, std::ptr::null_mut())
    } else {
        // SAFETY: non-null callbacks struct.
        let f = unsafe { &*functions };
        (f.logger, f.component_environment)
    };
    let cname = c_text(name.as_deref().unwrap_or(""));
    let fail = |msg: &str| {
        log_to(logger, env, &cname, ERROR, "logStatusError", &format!("fmi2Instantiate: {msg}"));
        std::ptr::null_mut()
    };
    guard(
        std::ptr::null_mut(),
        |m| log_to(logger, env, &cname, ERROR, "logStatusError", m),
        || {
            if let Err(msg) = eom_runtime::cpu::check() {
                return fail(&msg);
            }
            let Some(name) = name else { return fail("instanceName is null") };
            let kind = match kind {
                0 => Kind::ModelExchange,
                1 => Kind::CoSimulation,
                k => return fail(&format!("fmuType {k} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)")),
            };
            let Some(guid) = guid else { return fail("fmuGUID is null") };
            let Some(res) = resources else { return fail("fmuResourceLocation is null") };
            let dir = match resources_from_uri(&res) {
                Ok(d) => d,
                Err(e) => return fail(&e),
            };
            match Instance::new(&name, kind, &guid, &dir) {
                Ok(mut inst) => {
                    inst.logging = logging_on != 0;
                    Box::into_raw(Box::new(Component { inst, logger, env, name: cname.clone() })) as *mut c_void
                }
                Err(e) => fail(&e),
            }
        },
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: a component fmi2Instantiate returned, freed once.
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    tol_defined: c_int,
    tol: f64,
    start: f64,
    _stop_defined: c_int,
    _stop: f64,
) -> Status {
    unsafe { call(c, |k| k.inst.setup("fmi2SetupExperiment", (tol_defined != 0).then_some(tol), start)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    unsafe { call(c, |k| k.inst.enter_initialization("fmi2EnterInitializationMode")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
    unsafe { call(c, |k| k.inst.exit_initialization("fmi2ExitInitializationMode")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    unsafe { call(c, |k| k.inst.terminate("fmi2Terminate")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    unsafe {
        call(c, |k| {
            k.inst.reset();
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(c: *mut c_void, vr: *const c_uint, nvr: usize, value: *mut f64) -> Status {
    unsafe {
        call(c, |k| {
            let f = "fmi2GetReal";
            k.inst.expect(f, &[Mode::Initialization, Mode::Event, Mode::Continuous, Mode::Step, Mode::Terminated])?;
            let vrs = slice(vr, nvr).ok_or_else(|| bad_pointer(f))?;
            let out = slice_mut(value, nvr).ok_or_else(|| bad_pointer(f))?;
            k.inst.get_real(f, vrs, out)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(c: *mut c_void, vr: *const c_uint, nvr: usize, value: *const f64) -> Status {
    unsafe {
        call(c, |k| {
            let f = "fmi2SetReal";
            let vrs = slice(vr, nvr).ok_or_else(|| bad_pointer(f))?;
            let vals = slice(value, nvr).ok_or_else(|| bad_pointer(f))?;
            k.inst.set_real(f, vrs, vals)
        })
    }
}

/// The model has Real variables only: any value reference of another type
/// is unknown.
fn none_of_type(func: &str, vrs: &[c_uint]) -> Outcome {
    match vrs.first() {
        None => Ok(()),
        Some(vr) => Err(Fault(format!("{func}: unknown value reference {vr} (the model has Real variables only)"))),
    }
}

unsafe fn typed(c: *mut c_void, func: &str, vr: *const c_uint, nvr: usize) -> Status {
    unsafe { call(c, |_| none_of_type(func, slice(vr, nvr).ok_or_else(|| bad_pointer(func))?)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(c: *mut c_void, vr: *const c_uint, nvr: usize, _v: *mut c_int) -> Status {
    unsafe { typed(c, "fmi2GetInteger", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(c: *mut c_void, vr: *const c_uint, nvr: usize, _v: *const c_int) -> Status {
    unsafe { typed(c, "fmi2SetInteger", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(c: *mut c_void, vr: *const c_uint, nvr: usize, _v: *mut c_int) -> Status {
    unsafe { typed(c, "fmi2GetBoolean", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(c: *mut c_void, vr: *const c_uint, nvr: usize, _v: *const c_int) -> Status {
    unsafe { typed(c, "fmi2SetBoolean", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    _v: *mut *const c_char,
) -> Status {
    unsafe { typed(c, "fmi2GetString", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    _v: *const *const c_char,
) -> Status {
    unsafe { typed(c, "fmi2SetString", vr, nvr) }
}

unsafe fn unsupported(c: *mut c_void, what: &str) -> Status {
    unsafe { call(c, |_| Err(Fault(format!("{what} is not supported by this FMU (see modelDescription.xml)")))) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, _s: *mut *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi2GetFMUstate") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, _s: *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi2SetFMUstate") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, _s: *mut *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi2FreeFMUstate") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: *mut c_void, _s: *mut c_void, _n: *mut usize) -> Status {
    unsafe { unsupported(c, "fmi2SerializedFMUstateSize") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: *mut c_void, _s: *mut c_void, _b: *mut c_char, _n: usize) -> Status {
    unsafe { unsupported(c, "fmi2SerializeFMUstate") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    _b: *const c_char,
    _n: usize,
    _s: *mut *mut c_void,
) -> Status {
    unsafe { unsupported(c, "fmi2DeSerializeFMUstate") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _u: *const c_uint,
    _nu: usize,
    _z: *const c_uint,
    _nz: usize,
    _dv: *const f64,
    _dz: *mut f64,
) -> Status {
    unsafe { unsupported(c, "fmi2GetDirectionalDerivative") }
}

// Model Exchange

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: *mut c_void) -> Status {
    unsafe { call(c, |k| k.inst.enter_event("fmi2EnterEventMode")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: *mut c_void, info: *mut EventInfo) -> Status {
    unsafe {
        call(c, |k| {
            let f = "fmi2NewDiscreteStates";
            k.inst.update_discrete(f)?;
            let info = slice_mut(info, 1).ok_or_else(|| bad_pointer(f))?;
            info[0] = EventInfo {
                new_discrete_states_needed: 0,
                terminate_simulation: 0,
                nominals_changed: 0,
                values_changed: 0,
                next_event_time_defined: 0,
                next_event_time: 0.0,
            };
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: *mut c_void) -> Status {
    unsafe { call(c, |k| k.inst.enter_continuous("fmi2EnterContinuousTimeMode")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: *mut c_void,
    _no_set_prior: c_int,
    enter_event: *mut c_int,
    terminate: *mut c_int,
) -> Status {
    unsafe {
        call(c, |k| {
            let f = "fmi2CompletedIntegratorStep";
            k.inst.completed_step(f)?;
            slice_mut(enter_event, 1).ok_or_else(|| bad_pointer(f))?[0] = 0;
            slice_mut(terminate, 1).ok_or_else(|| bad_pointer(f))?[0] = 0;
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: *mut c_void, t: f64) -> Status {
    unsafe { call(c, |k| k.inst.set_time("fmi2SetTime", t)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: *mut c_void, x: *const f64, nx: usize) -> Status {
    unsafe {
        call(c, |k| {
            let f = "fmi2SetContinuousStates";
            k.inst.set_states(f, slice(x, nx).ok_or_else(|| bad_pointer(f))?)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(c: *mut c_void, dx: *mut f64, nx: usize) -> Status {
    unsafe {
        call(c, |k| {
            let f = "fmi2GetDerivatives";
            let out = slice_mut(dx, nx).ok_or_else(|| bad_pointer(f))?;
            let d = k.inst.derivatives(f)?;
            if d.len() != nx {
                return Err(Fault(format!("{f}: {nx} derivatives asked, the model has {}", d.len())));
            }
            out.copy_from_slice(&d);
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: *mut c_void, _z: *mut f64, ni: usize) -> Status {
    unsafe {
        call(c, |_| match ni {
            0 => Ok(()),
            n => Err(Fault(format!("fmi2GetEventIndicators: {n} asked, the model has none"))),
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: *mut c_void, x: *mut f64, nx: usize) -> Status {
    unsafe {
        call(c, |k| {
            let f = "fmi2GetContinuousStates";
            k.inst.states(f, slice_mut(x, nx).ok_or_else(|| bad_pointer(f))?)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(c: *mut c_void, x: *mut f64, nx: usize) -> Status {
    unsafe {
        call(c, |k| {
            let f = "fmi2GetNominalsOfContinuousStates";
            k.inst.nominals(f, slice_mut(x, nx).ok_or_else(|| bad_pointer(f))?)
        })
    }
}

// Co-Simulation

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    _order: *const c_int,
    _v: *const f64,
) -> Status {
    unsafe {
        call(c, |_| match nvr {
            0 => Ok(()),
            _ => Err(Fault(format!(
                "fmi2SetRealInputDerivatives: inputs are held over a step (canInterpolateInputs is false); value reference {}",
                slice(vr, 1).and_then(|s| s.first().copied()).unwrap_or(0)
            ))),
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    _nvr: usize,
    _order: *const c_int,
    _v: *mut f64,
) -> Status {
    unsafe { unsupported(c, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0)") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, _no_set_prior: c_int) -> Status {
    unsafe { call(c, |k| k.inst.do_step("fmi2DoStep", t, h)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi2CancelStep (steps are never pending)") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, _v: *mut c_int) -> Status {
    unsafe { discard(c, "fmi2GetStatus") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, v: *mut f64) -> Status {
    // fmi2LastSuccessfulTime (2): the instance's time
    if kind != 2 {
        return unsafe { discard(c, "fmi2GetRealStatus") };
    }
    unsafe {
        call(c, |k| {
            let f = "fmi2GetRealStatus";
            slice_mut(v, 1).ok_or_else(|| bad_pointer(f))?[0] = k.inst.time();
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _kind: c_int, _v: *mut c_int) -> Status {
    unsafe { discard(c, "fmi2GetIntegerStatus") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, _kind: c_int, _v: *mut c_int) -> Status {
    unsafe { discard(c, "fmi2GetBooleanStatus") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(c: *mut c_void, _kind: c_int, _v: *mut *const c_char) -> Status {
    unsafe { discard(c, "fmi2GetStringStatus") }
}

/// A status query this FMU has no answer to (steps are synchronous):
/// `fmi2Discard`, as the standard asks.
unsafe fn discard(c: *mut c_void, func: &str) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a component fmi2Instantiate returned.
    let comp = unsafe { &*(c as *const Component) };
    comp.log(DISCARD, "logStatusDiscard", &format!("{func}: no such status (steps are never pending)"));
    DISCARD
}
