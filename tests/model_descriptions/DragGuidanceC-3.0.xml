<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="DragGuidanceC" instantiationToken="{2aa0a188-9cd8-664e-2be5-9fa99ea2848c}" description="ISS drag-tracking entry guidance (bank-angle magnitude) with a high-gain observer of the drag rate (native C)" generationTool="entry-cosim native build (C, FMI 3.0 headers)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="DragGuidanceC" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesIntermediateUpdate="false"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m/s3">
      <BaseUnit m="1" s="-3"/>
    </Unit>
    <Unit name="m/s4">
      <BaseUnit m="1" s="-4"/>
    </Unit>
    <Unit name="m2/s2">
      <BaseUnit m="2" s="-2"/>
    </Unit>
    <Unit name="m3/s2">
      <BaseUnit m="3" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1000.0" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="56" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="drag_accel" valueReference="0" description="Measured drag acceleration D" causality="input" variability="continuous" unit="m/s2" start="0.0"/>
    <Float64 name="lift_accel" valueReference="1" description="Measured lift acceleration L" causality="input" variability="continuous" unit="m/s2" start="0.0"/>
    <Float64 name="velocity" valueReference="2" description="Navigated speed V" causality="input" variability="continuous" unit="m/s" start="6750.0"/>
    <Float64 name="flight_path_angle" valueReference="3" description="Navigated flight-path angle gamma" causality="input" variability="continuous" unit="rad" start="-0.25132741228718347"/>
    <Float64 name="radius" valueReference="4" description="Navigated radial distance r" causality="input" variability="continuous" unit="m" start="3523100.0"/>
    <Float64 name="drag_rate" valueReference="5" description="Measured drag rate dD/dt; used only when drag_rate_source is 'measured'" causality="input" variability="continuous" unit="m/s3" start="0.0"/>
    <Float64 name="downrange" valueReference="6" description="Navigated downrange S along the entry great circle; used only when range_update is on" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="longitude" valueReference="7" description="Navigated longitude; used only when lateral is on" causality="input" variability="continuous" unit="rad" start="0.0"/>
    <Float64 name="latitude" valueReference="8" description="Navigated latitude; used only when lateral is on" causality="input" variability="continuous" unit="rad" start="0.0"/>
    <Float64 name="heading" valueReference="9" description="Navigated heading chi, from north towards east; used only when lateral is on" causality="input" variability="continuous" unit="rad" start="1.5707963267948966"/>
    <Float64 name="eps0" valueReference="10" description="Guidance gain epsilon_0 (closed loop x1'' = -(a/eps0^2) x1 - (b/eps0) x1')" causality="parameter" variability="fixed" unit="s" min="0.0" start="5.0"/>
    <Float64 name="a" valueReference="11" description="Guidance gain a" causality="parameter" variability="fixed" unit="1" min="0.0" start="1.982"/>
    <Float64 name="b" valueReference="12" description="Guidance gain b" causality="parameter" variability="fixed" unit="1" min="0.0" start="3.0"/>
    <Float64 name="l1" valueReference="13" description="Observer gain l1" causality="parameter" variability="fixed" unit="1" min="0.0" start="2.0"/>
    <Float64 name="l2" valueReference="14" description="Observer gain l2" causality="parameter" variability="fixed" unit="1" min="0.0" start="1.0"/>
    <Float64 name="eps" valueReference="15" description="Observer gain epsilon (observer poles at the roots of s^2 + (l1/eps) s + l2/eps^2)" causality="parameter" variability="fixed" unit="s" min="0.0" start="0.481"/>
    <Float64 name="scale_height" valueReference="16" description="Scale height h_s of the guidance's atmosphere model" causality="parameter" variability="fixed" unit="m" min="0.0" start="9354.5"/>
    <Float64 name="mu" valueReference="17" description="Gravitational parameter of the guidance's gravity model" causality="parameter" variability="fixed" unit="m3/s2" min="0.0" start="42828000000000.0"/>
    <Float64 name="drag_average_period" valueReference="18" description="Window P of an integrating accelerometer, when the drag and lift inputs are their means over [t - P, t] (velocity increments / P): the guidance brings them forward to t with its own drag-rate estimate, D = mean + D' P/2 - D*'' P^2/6, before the law and the observer use them. 0: the inputs are instantaneous" causality="parameter" variability="fixed" unit="s" min="0.0" start="0.0"/>
    <String name="drag_rate_source" valueReference="19" description="Drag rate fed to the guidance law: 'observer' (high-gain observer estimate) or 'measured' (the drag_rate input: the paper's state-feedback case)" causality="parameter" variability="fixed">
      <Start value="observer"/>
    </String>
    <String name="observer_discretization" valueReference="20" description="Observer update over one sample period: 'exact' (zero-order-hold equivalent), 'euler' or 'rk4'" causality="parameter" variability="fixed">
      <Start value="exact"/>
    </String>
    <String name="indexing" valueReference="21" description="Independent variable of the reference drag: 'time' (the paper's D*(t)) or 'energy' (D*(E), E = V^2/2 - mu/r, with the law's error dynamics re-derived; see controller/modes.py)" causality="parameter" variability="fixed">
      <Start value="time"/>
    </String>
    <Boolean name="range_update" valueReference="22" description="Scale the reference drag in flight by the filtered ratio of the reference's range to go to the vehicle's (target_downrange - downrange input)" causality="parameter" variability="fixed" start="false"/>
    <Float64 name="range_update_time_constant" valueReference="23" description="Time constant tau of the range-update filter" causality="parameter" variability="fixed" unit="s" min="0.001" max="10000.0" start="2.0"/>
    <Float64 name="range_update_freeze_range" valueReference="24" description="The range-update scale is held once the range to go falls below this" causality="parameter" variability="fixed" unit="m" min="0.0" max="1000000.0" start="3000.0"/>
    <Float64 name="target_downrange" valueReference="25" description="Downrange of the target (range update: range to go = target_downrange - downrange)" causality="parameter" variability="fixed" unit="m" min="0.0" start="723323.7832210179"/>
    <Boolean name="lateral" valueReference="26" description="Lateral logic: the bank's sign chosen by bank reversals that keep the target offset inside a velocity-scheduled corridor, the bank magnitude kept in [lateral_bank_margin, pi - lateral_bank_margin] (docs/lateral.md); off: the paper's law, bank magnitude only" causality="parameter" variability="fixed" start="false"/>
    <Float64 name="lateral_corridor_low" valueReference="27" description="Corridor half-width at V &lt;= corridor_velocity_low (lateral logic)" causality="parameter" variability="fixed" unit="m" min="0.0" max="100000.0" start="250.0"/>
    <Float64 name="lateral_corridor_high" valueReference="28" description="Corridor half-width at V &gt;= corridor_velocity_high (lateral logic)" causality="parameter" variability="fixed" unit="m" min="0.0" max="1000000.0" start="7000.0"/>
    <Float64 name="lateral_corridor_velocity_low" valueReference="29" description="Velocity of the narrow end (lateral logic)" causality="parameter" variability="fixed" unit="m/s" min="0.0" max="10000.0" start="503.0"/>
    <Float64 name="lateral_corridor_velocity_high" valueReference="30" description="Velocity of the wide end (lateral logic)" causality="parameter" variability="fixed" unit="m/s" min="0.0" max="10000.0" start="6750.0"/>
    <Float64 name="lateral_corridor_exponent" valueReference="31" description="Shape p of the corridor in velocity (1: linear) (lateral logic)" causality="parameter" variability="fixed" unit="1" min="0.1" max="10.0" start="1.0"/>
    <Float64 name="lateral_reversal_min_interval" valueReference="32" description="Least time between two reversals (lateral logic)" causality="parameter" variability="fixed" unit="s" min="0.0" max="1000.0" start="20.0"/>
    <Float64 name="lateral_reversal_min_velocity" valueReference="33" description="No reversal at or below this velocity (lateral logic)" causality="parameter" variability="fixed" unit="m/s" min="0.0" max="10000.0" start="0.0"/>
    <Float64 name="lateral_reversal_max_swing" valueReference="34" description="A reversal needing a larger bank swing waits (unless the crossrange is critical) (lateral logic)" causality="parameter" variability="fixed" unit="rad" min="0.0" max="3.141592653589793" start="0.5235987755982988"/>
    <Float64 name="lateral_critical_corridor_factor" valueReference="35" description="Beyond this multiple of the corridor a reversal no longer waits for a cheap swing (lateral logic)" causality="parameter" variability="fixed" unit="1" min="1.0" max="100.0" start="2.0"/>
    <Float64 name="lateral_bank_margin" valueReference="36" description="Bank magnitude kept in [m, pi - m] (lateral logic)" causality="parameter" variability="fixed" unit="rad" min="0.0" max="1.5707963267948966" start="0.17453292519943295"/>
    <Float64 name="target_longitude" valueReference="37" description="Longitude of the target (lateral logic); the default is the range update's target, 12.2 deg downrange of the entry along the equator" causality="parameter" variability="fixed" unit="rad" min="-6.283185307179586" max="6.283185307179586" start="0.2129301687433082"/>
    <Float64 name="target_latitude" valueReference="38" description="Latitude of the target (lateral logic)" causality="parameter" variability="fixed" unit="rad" min="-1.5707963267948966" max="1.5707963267948966" start="0.0"/>
    <Float64 name="planet_radius" valueReference="39" description="Reference radius r0 of the guidance's target geometry: the target offset is r0 asin(t . n)" causality="parameter" variability="fixed" unit="m" min="0.0" start="3397000.0"/>
    <Float64 name="bank_angle" valueReference="40" description="Commanded bank angle sigma = arccos(u), in [0, pi]; with lateral on, signed (+ turns right, towards east from north) by the lateral logic, in [-pi, pi]" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="bank_cos" valueReference="41" description="Command u = cos(sigma), saturated to [-1, 1] (to [-cos m, cos m] with lateral on, m = lateral_bank_margin)" causality="output" variability="continuous" unit="1"/>
    <Float64 name="bank_cos_unsaturated" valueReference="42" description="Guidance law output before saturation (the command is saturated when its magnitude exceeds 1)" causality="output" variability="continuous" unit="1"/>
    <Float64 name="drag_ref" valueReference="43" description="Reference drag D*(t)" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="drag_rate_ref" valueReference="44" description="Reference drag rate D*'(t)" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="drag_ddot_ref" valueReference="45" description="Reference drag second derivative D*''(t)" causality="output" variability="continuous" unit="m/s4"/>
    <Float64 name="drag_error" valueReference="46" description="Drag tracking error x1 = D - D*" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="drag_rate_estimate" valueReference="47" description="Observer estimate of the drag rate, D*' + xh2" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="drag_error_estimate" valueReference="48" description="Observer state xh1 (estimate of x1)" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="drag_rate_error_estimate" valueReference="49" description="Observer state xh2 (estimate of x2 = D' - D*')" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="drag_rate_used" valueReference="50" description="Drag rate the law used: the estimate or the measurement" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="range_scale" valueReference="51" description="Range-update scale k of the reference drag (1 without the update)" causality="output" variability="continuous" unit="1"/>
    <Float64 name="specific_energy" valueReference="52" description="Specific energy E = V^2/2 - mu/r of the navigated state" causality="output" variability="continuous" unit="m2/s2"/>
    <Float64 name="target_offset" valueReference="53" description="Lateral error delta = r0 asin(t . n): the target's distance from the velocity plane, positive to the left (from the longitude, latitude and heading inputs; about 0 when they are left at their start values)" causality="output" variability="continuous" unit="m"/>
    <Float64 name="lateral_corridor" valueReference="54" description="Half-width d(V) of the lateral logic's corridor at this sample's velocity" causality="output" variability="continuous" unit="m"/>
    <Int32 name="bank_reversals" valueReference="55" description="Bank reversals of the lateral logic so far (0 with lateral off)" causality="output" variability="discrete"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="40" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="41" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="42" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="43" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="44" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="45" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="46" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="47" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="48" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="49" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="50" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="51" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="52" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="53" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="54" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="55" dependencies="0 1 2 3 4 5 6 7 8 9" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="40"/>
    <InitialUnknown valueReference="41"/>
    <InitialUnknown valueReference="42"/>
    <InitialUnknown valueReference="43"/>
    <InitialUnknown valueReference="44"/>
    <InitialUnknown valueReference="45"/>
    <InitialUnknown valueReference="46"/>
    <InitialUnknown valueReference="47"/>
    <InitialUnknown valueReference="48"/>
    <InitialUnknown valueReference="49"/>
    <InitialUnknown valueReference="50"/>
    <InitialUnknown valueReference="51"/>
    <InitialUnknown valueReference="52"/>
    <InitialUnknown valueReference="53"/>
    <InitialUnknown valueReference="54"/>
    <InitialUnknown valueReference="55"/>
  </ModelStructure>
</fmiModelDescription>
