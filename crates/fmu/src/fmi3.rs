//! The FMI 3.0 C interface (`fmi3Functions.h`), Model Exchange and
//! Co-Simulation, over [`Instance`].
//!
//! Statuses: `fmi3OK` 0, `fmi3Warning` 1, `fmi3Discard` 2, `fmi3Error` 3,
//! `fmi3Fatal` 4. Every refused call is logged through the importer's
//! `logMessage` (category `logStatusError`) and returns `fmi3Error`; a null
//! instance returns `fmi3Error` unlogged. Scheduled Execution, clocks,
//! FMU states and directional derivatives are not provided (the model
//! description says so); their functions exist, as the standard requires,
//! and refuse.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::ffi::{guard, slice, slice_mut, text};
use crate::instance::{Fault, Instance, Kind, Mode, Outcome};
use std::ffi::{CString, c_char, c_void};
use std::path::PathBuf;

type Status = i32;
const OK: Status = 0;
const ERROR: Status = 3;
type Vr = u32;

/// `fmi3LogMessageCallback`.
pub type LogMessage = unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);

struct Component {
    inst: Instance,
    logger: Option<LogMessage>,
    env: *mut c_void,
}

fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

fn log_to(logger: Option<LogMessage>, env: *mut c_void, status: Status, category: &str, msg: &str) {
    if let Some(l) = logger {
        let (cat, m) = (c_text(category), c_text(msg));
        // SAFETY: the importer's callback with NUL-terminated strings.
        unsafe { l(env, status, cat.as_ptr(), m.as_ptr()) }
    }
}

/// Runs `f` on the instance behind `c`, turning a fault or a panic into a
/// logged `fmi3Error`.
unsafe fn call(c: *mut c_void, f: impl FnOnce(&mut Instance) -> Outcome) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null instance is one an fmi3Instantiate* returned.
    let comp = unsafe { &mut *(c as *mut Component) };
    let (logger, env) = (comp.logger, comp.env);
    guard(
        ERROR,
        |m| log_to(logger, env, ERROR, "logStatusError", m),
        || match f(&mut comp.inst) {
            Ok(()) => OK,
            Err(Fault(msg)) => {
                log_to(logger, env, ERROR, "logStatusError", &msg);
                ERROR
            }
        },
    )
}

fn bad_pointer(func: &str) -> Fault {
    Fault(format!("{func}: a null pointer where values were expected"))
}

/// Writes `v` through an out-pointer.
fn put<T>(func: &str, p: *mut T, v: T) -> Outcome {
    // SAFETY: a non-null out-pointer of the importer's.
    unsafe { slice_mut(p, 1) }.ok_or_else(|| bad_pointer(func))?[0] = v;
    Ok(())
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: *mut c_void,
    on: bool,
    _n: usize,
    _cats: *const *const c_char,
) -> Status {
    unsafe {
        call(c, |i| {
            i.logging = on;
            Ok(())
        })
    }
}

unsafe fn instantiate(
    kind: Kind,
    name: *const c_char,
    token: *const c_char,
    resources: *const c_char,
    logging_on: bool,
    env: *mut c_void,
    logger: Option<LogMessage>,
) -> *mut c_void {
    // SAFETY: NUL-terminated strings from the importer.
    let (name, token, resources) = unsafe { (text(name), text(token), text(resources)) };
    let func = match kind {
        Kind::ModelExchange => "fmi3InstantiateModelExchange",
        Kind::CoSimulation => "fmi3InstantiateCoSimulation",
    };
    let fail = |msg: &str| {
        log_to(logger, env, ERROR, "logStatusError", &format!("{func}: {msg}"));
        std::ptr::null_mut()
    };
    guard(
        std::ptr::null_mut(),
        |m| log_to(logger, env, ERROR, "logStatusError", m),
        || {
            if let Err(msg) = eom_runtime::cpu::check() {
                return fail(&msg);
            }
            let Some(name) = name else { return fail("instanceName is null") };
            let Some(token) = token else { return fail("instantiationToken is null") };
            let Some(res) = resources else { return fail("resourcePath is null (the FMU has resources)") };
            match Instance::new(&name, kind, &token, &PathBuf::from(res)) {
                Ok(mut inst) => {
                    inst.logging = logging_on;
                    Box::into_raw(Box::new(Component { inst, logger, env })) as *mut c_void
                }
                Err(e) => fail(&e),
            }
        },
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    name: *const c_char,
    token: *const c_char,
    resources: *const c_char,
    _visible: bool,
    logging_on: bool,
    env: *mut c_void,
    logger: Option<LogMessage>,
) -> *mut c_void {
    unsafe { instantiate(Kind::ModelExchange, name, token, resources, logging_on, env, logger) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    name: *const c_char,
    token: *const c_char,
    resources: *const c_char,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required: *const Vr,
    _n_required: usize,
    env: *mut c_void,
    logger: Option<LogMessage>,
    _intermediate_update: *mut c_void,
) -> *mut c_void {
    if event_mode_used {
        log_to(
            logger,
            env,
            ERROR,
            "logStatusError",
            "fmi3InstantiateCoSimulation: event mode is not supported (hasEventMode is false)",
        );
        return std::ptr::null_mut();
    }
    unsafe { instantiate(Kind::CoSimulation, name, token, resources, logging_on, env, logger) }
}

#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _name: *const c_char,
    _token: *const c_char,
    _resources: *const c_char,
    _visible: bool,
    _logging_on: bool,
    env: *mut c_void,
    logger: Option<LogMessage>,
    _clock_update: *mut c_void,
    _lock: *mut c_void,
    _unlock: *mut c_void,
) -> *mut c_void {
    log_to(
        logger,
        env,
        ERROR,
        "logStatusError",
        "fmi3InstantiateScheduledExecution: this FMU has no Scheduled Execution interface",
    );
    std::ptr::null_mut()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: an instance fmi3Instantiate* returned, freed once.
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: *mut c_void,
    tol_defined: bool,
    tol: f64,
    start: f64,
    _stop_defined: bool,
    _stop: f64,
) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3EnterInitializationMode";
            i.setup(f, tol_defined.then_some(tol), start)?;
            i.enter_initialization(f)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: *mut c_void) -> Status {
    unsafe { call(c, |i| i.exit_initialization("fmi3ExitInitializationMode")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(c: *mut c_void) -> Status {
    unsafe { call(c, |i| i.enter_event("fmi3EnterEventMode")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(c: *mut c_void) -> Status {
    unsafe { call(c, |i| i.terminate("fmi3Terminate")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(c: *mut c_void) -> Status {
    unsafe {
        call(c, |i| {
            i.reset();
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(c: *mut c_void, vr: *const Vr, nvr: usize, v: *mut f64, nv: usize) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3GetFloat64";
            i.expect(f, &[Mode::Initialization, Mode::Event, Mode::Continuous, Mode::Step, Mode::Terminated])?;
            if nv != nvr {
                return Err(Fault(format!("{f}: {nv} values for {nvr} scalar value references")));
            }
            let vrs = slice(vr, nvr).ok_or_else(|| bad_pointer(f))?;
            i.get_real(f, vrs, slice_mut(v, nv).ok_or_else(|| bad_pointer(f))?)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(c: *mut c_void, vr: *const Vr, nvr: usize, v: *const f64, nv: usize) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3SetFloat64";
            if nv != nvr {
                return Err(Fault(format!("{f}: {nv} values for {nvr} scalar value references")));
            }
            let vrs = slice(vr, nvr).ok_or_else(|| bad_pointer(f))?;
            i.set_real(f, vrs, slice(v, nv).ok_or_else(|| bad_pointer(f))?)
        })
    }
}

/// The model has Float64 variables only: any value reference of another
/// type is unknown (none given is a no-op).
unsafe fn none_of_type(c: *mut c_void, func: &str, vr: *const Vr, nvr: usize) -> Status {
    unsafe {
        call(c, |_| match slice(vr, nvr).ok_or_else(|| bad_pointer(func))?.first() {
            None => Ok(()),
            Some(v) => {
                Err(Fault(format!("{func}: unknown value reference {v} (the model has Float64 variables only)")))
            }
        })
    }
}

// The typed accessors of the types the model does not use: each refuses
// any value reference. One macro stamps the C signatures, which differ only
// in the value type (a function cannot be generic across `no_mangle`).
macro_rules! typed_accessors {
    ($($get:ident $set:ident $t:ty;)*) => {$(
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(c: *mut c_void, vr: *const Vr, nvr: usize, _v: *mut $t, _nv: usize) -> Status {
            unsafe { none_of_type(c, stringify!($get), vr, nvr) }
        }
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(c: *mut c_void, vr: *const Vr, nvr: usize, _v: *const $t, _nv: usize) -> Status {
            unsafe { none_of_type(c, stringify!($set), vr, nvr) }
        }
    )*};
}

typed_accessors! {
    fmi3GetFloat32 fmi3SetFloat32 f32;
    fmi3GetInt8 fmi3SetInt8 i8;
    fmi3GetUInt8 fmi3SetUInt8 u8;
    fmi3GetInt16 fmi3SetInt16 i16;
    fmi3GetUInt16 fmi3SetUInt16 u16;
    fmi3GetInt32 fmi3SetInt32 i32;
    fmi3GetUInt32 fmi3SetUInt32 u32;
    fmi3GetInt64 fmi3SetInt64 i64;
    fmi3GetUInt64 fmi3SetUInt64 u64;
    fmi3GetBoolean fmi3SetBoolean bool;
    fmi3GetString fmi3SetString *const c_char;
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    c: *mut c_void,
    vr: *const Vr,
    nvr: usize,
    _s: *mut usize,
    _v: *mut *const u8,
    _nv: usize,
) -> Status {
    unsafe { none_of_type(c, "fmi3GetBinary", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    c: *mut c_void,
    vr: *const Vr,
    nvr: usize,
    _s: *const usize,
    _v: *const *const u8,
    _nv: usize,
) -> Status {
    unsafe { none_of_type(c, "fmi3SetBinary", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(c: *mut c_void, vr: *const Vr, nvr: usize, _v: *mut bool) -> Status {
    unsafe { none_of_type(c, "fmi3GetClock", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(c: *mut c_void, vr: *const Vr, nvr: usize, _v: *const bool) -> Status {
    unsafe { none_of_type(c, "fmi3SetClock", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    c: *mut c_void,
    vr: *const Vr,
    nvr: usize,
    _i: *mut f64,
    _q: *mut i32,
) -> Status {
    unsafe { none_of_type(c, "fmi3GetIntervalDecimal", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    c: *mut c_void,
    vr: *const Vr,
    nvr: usize,
    _n: *mut u64,
    _r: *mut u64,
    _q: *mut i32,
) -> Status {
    unsafe { none_of_type(c, "fmi3GetIntervalFraction", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftDecimal(c: *mut c_void, vr: *const Vr, nvr: usize, _s: *mut f64) -> Status {
    unsafe { none_of_type(c, "fmi3GetShiftDecimal", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    c: *mut c_void,
    vr: *const Vr,
    nvr: usize,
    _n: *mut u64,
    _r: *mut u64,
) -> Status {
    unsafe { none_of_type(c, "fmi3GetShiftFraction", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: *mut c_void, vr: *const Vr, nvr: usize, _i: *const f64) -> Status {
    unsafe { none_of_type(c, "fmi3SetIntervalDecimal", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    c: *mut c_void,
    vr: *const Vr,
    nvr: usize,
    _n: *const u64,
    _r: *const u64,
) -> Status {
    unsafe { none_of_type(c, "fmi3SetIntervalFraction", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftDecimal(c: *mut c_void, vr: *const Vr, nvr: usize, _s: *const f64) -> Status {
    unsafe { none_of_type(c, "fmi3SetShiftDecimal", vr, nvr) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    c: *mut c_void,
    vr: *const Vr,
    nvr: usize,
    _n: *const u64,
    _r: *const u64,
) -> Status {
    unsafe { none_of_type(c, "fmi3SetShiftFraction", vr, nvr) }
}

unsafe fn unsupported(c: *mut c_void, what: &str) -> Status {
    unsafe { call(c, |_| Err(Fault(format!("{what} is not supported by this FMU (see modelDescription.xml)")))) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: *mut c_void, _vr: Vr, _n: *mut usize) -> Status {
    unsafe { unsupported(c, "fmi3GetNumberOfVariableDependencies (the dependencies are in modelDescription.xml)") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: *mut c_void,
    _dependent: Vr,
    _ei: *mut usize,
    _ind: *mut Vr,
    _eii: *mut usize,
    _kinds: *mut i32,
    _n: usize,
) -> Status {
    unsafe { unsupported(c, "fmi3GetVariableDependencies (the dependencies are in modelDescription.xml)") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(c: *mut c_void, _s: *mut *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi3GetFMUState") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(c: *mut c_void, _s: *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi3SetFMUState") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(c: *mut c_void, _s: *mut *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi3FreeFMUState") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: *mut c_void, _s: *mut c_void, _n: *mut usize) -> Status {
    unsafe { unsupported(c, "fmi3SerializedFMUStateSize") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(c: *mut c_void, _s: *mut c_void, _b: *mut u8, _n: usize) -> Status {
    unsafe { unsupported(c, "fmi3SerializeFMUState") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: *mut c_void,
    _b: *const u8,
    _n: usize,
    _s: *mut *mut c_void,
) -> Status {
    unsafe { unsupported(c, "fmi3DeserializeFMUState") }
}

#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: *mut c_void,
    _u: *const Vr,
    _nu: usize,
    _k: *const Vr,
    _nk: usize,
    _seed: *const f64,
    _ns: usize,
    _sens: *mut f64,
    _nsens: usize,
) -> Status {
    unsafe { unsupported(c, "fmi3GetDirectionalDerivative") }
}

#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: *mut c_void,
    _u: *const Vr,
    _nu: usize,
    _k: *const Vr,
    _nk: usize,
    _seed: *const f64,
    _ns: usize,
    _sens: *mut f64,
    _nsens: usize,
) -> Status {
    unsafe { unsupported(c, "fmi3GetAdjointDerivative") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi3EnterConfigurationMode (the model has no structural parameters)") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi3ExitConfigurationMode") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    c: *mut c_void,
    _vr: *const Vr,
    _nvr: usize,
    _orders: *const i32,
    _v: *mut f64,
    _nv: usize,
) -> Status {
    unsafe { unsupported(c, "fmi3GetOutputDerivatives (maxOutputDerivativeOrder is 0)") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: *mut c_void) -> Status {
    unsafe { call(c, |i| i.update_discrete("fmi3EvaluateDiscreteStates")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: *mut c_void,
    need_update: *mut bool,
    terminate: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_defined: *mut bool,
    next_time: *mut f64,
) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3UpdateDiscreteStates";
            i.update_discrete(f)?;
            for p in [need_update, terminate, nominals_changed, values_changed, next_defined] {
                put(f, p, false)?;
            }
            put(f, next_time, 0.0)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: *mut c_void) -> Status {
    unsafe { call(c, |i| i.enter_continuous("fmi3EnterContinuousTimeMode")) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: *mut c_void,
    _no_set_prior: bool,
    enter_event: *mut bool,
    terminate: *mut bool,
) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3CompletedIntegratorStep";
            i.completed_step(f)?;
            put(f, enter_event, false)?;
            put(f, terminate, false)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(c: *mut c_void, t: f64) -> Status {
    unsafe { call(c, |i| i.set_time("fmi3SetTime", t)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(c: *mut c_void, x: *const f64, nx: usize) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3SetContinuousStates";
            i.set_states(f, slice(x, nx).ok_or_else(|| bad_pointer(f))?)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: *mut c_void, dx: *mut f64, nx: usize) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3GetContinuousStateDerivatives";
            let out = slice_mut(dx, nx).ok_or_else(|| bad_pointer(f))?;
            let d = i.derivatives(f)?;
            if d.len() != nx {
                return Err(Fault(format!("{f}: {nx} derivatives asked, the model has {}", d.len())));
            }
            out.copy_from_slice(&d);
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(c: *mut c_void, _z: *mut f64, ni: usize) -> Status {
    unsafe {
        call(c, |_| match ni {
            0 => Ok(()),
            n => Err(Fault(format!("fmi3GetEventIndicators: {n} asked, the model has none"))),
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(c: *mut c_void, x: *mut f64, nx: usize) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3GetContinuousStates";
            i.states(f, slice_mut(x, nx).ok_or_else(|| bad_pointer(f))?)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: *mut c_void, x: *mut f64, nx: usize) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3GetNominalsOfContinuousStates";
            i.nominals(f, slice_mut(x, nx).ok_or_else(|| bad_pointer(f))?)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: *mut c_void, n: *mut usize) -> Status {
    unsafe { call(c, |_| put("fmi3GetNumberOfEventIndicators", n, 0)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: *mut c_void, n: *mut usize) -> Status {
    unsafe { call(c, |i| put("fmi3GetNumberOfContinuousStates", n, i.model.desc.nx())) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterStepMode(c: *mut c_void) -> Status {
    unsafe {
        unsupported(c, "fmi3EnterStepMode (hasEventMode is false: the instance is in step mode after initialization)")
    }
}

#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    c: *mut c_void,
    t: f64,
    h: f64,
    _no_set_prior: bool,
    event_needed: *mut bool,
    terminate: *mut bool,
    early_return: *mut bool,
    last_time: *mut f64,
) -> Status {
    unsafe {
        call(c, |i| {
            let f = "fmi3DoStep";
            for p in [event_needed, terminate, early_return] {
                put(f, p, false)?;
            }
            let r = i.do_step(f, t, h);
            put(f, last_time, i.time())?;
            r
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ActivateModelPartition(c: *mut c_void, _clock: Vr, _t: f64) -> Status {
    unsafe { unsupported(c, "fmi3ActivateModelPartition") }
}
