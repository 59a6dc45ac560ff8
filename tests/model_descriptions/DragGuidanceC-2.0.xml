<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DragGuidanceC" guid="{2aa0a188-9cd8-664e-2be5-9fa99ea2848c}" description="ISS drag-tracking entry guidance (bank-angle magnitude) with a high-gain observer of the drag rate (native C)" generationTool="entry-cosim native build (C, FMI 2.0 headers)" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DragGuidanceC" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="instance.c"/>
      <File name="fmi2_glue.c"/>
      <File name="model.c"/>
      <File name="expm3.c"/>
    </SourceFiles>
  </CoSimulation>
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
    <ScalarVariable name="drag_accel" valueReference="0" description="Measured drag acceleration D" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="lift_accel" valueReference="1" description="Measured lift acceleration L" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="velocity" valueReference="2" description="Navigated speed V" causality="input" variability="continuous">
      <Real unit="m/s" start="6750.0"/>
    </ScalarVariable>
    <ScalarVariable name="flight_path_angle" valueReference="3" description="Navigated flight-path angle gamma" causality="input" variability="continuous">
      <Real unit="rad" start="-0.25132741228718347"/>
    </ScalarVariable>
    <ScalarVariable name="radius" valueReference="4" description="Navigated radial distance r" causality="input" variability="continuous">
      <Real unit="m" start="3523100.0"/>
    </ScalarVariable>
    <ScalarVariable name="drag_rate" valueReference="5" description="Measured drag rate dD/dt; used only when drag_rate_source is 'measured'" causality="input" variability="continuous">
      <Real unit="m/s3" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="downrange" valueReference="6" description="Navigated downrange S along the entry great circle; used only when range_update is on" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="longitude" valueReference="7" description="Navigated longitude; used only when lateral is on" causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="latitude" valueReference="8" description="Navigated latitude; used only when lateral is on" causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="heading" valueReference="9" description="Navigated heading chi, from north towards east; used only when lateral is on" causality="input" variability="continuous">
      <Real unit="rad" start="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="eps0" valueReference="10" description="Guidance gain epsilon_0 (closed loop x1'' = -(a/eps0^2) x1 - (b/eps0) x1')" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="5.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="a" valueReference="11" description="Guidance gain a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1.982" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="12" description="Guidance gain b" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="3.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="l1" valueReference="13" description="Observer gain l1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="2.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="l2" valueReference="14" description="Observer gain l2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="eps" valueReference="15" description="Observer gain epsilon (observer poles at the roots of s^2 + (l1/eps) s + l2/eps^2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.481" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="scale_height" valueReference="16" description="Scale height h_s of the guidance's atmosphere model" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="9354.5" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mu" valueReference="17" description="Gravitational parameter of the guidance's gravity model" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/s2" start="42828000000000.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="drag_average_period" valueReference="18" description="Window P of an integrating accelerometer, when the drag and lift inputs are their means over [t - P, t] (velocity increments / P): the guidance brings them forward to t with its own drag-rate estimate, D = mean + D' P/2 - D*'' P^2/6, before the law and the observer use them. 0: the inputs are instantaneous" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="drag_rate_source" valueReference="19" description="Drag rate fed to the guidance law: 'observer' (high-gain observer estimate) or 'measured' (the drag_rate input: the paper's state-feedback case)" causality="parameter" variability="fixed" initial="exact">
      <String start="observer"/>
    </ScalarVariable>
    <ScalarVariable name="observer_discretization" valueReference="20" description="Observer update over one sample period: 'exact' (zero-order-hold equivalent), 'euler' or 'rk4'" causality="parameter" variability="fixed" initial="exact">
      <String start="exact"/>
    </ScalarVariable>
    <ScalarVariable name="indexing" valueReference="21" description="Independent variable of the reference drag: 'time' (the paper's D*(t)) or 'energy' (D*(E), E = V^2/2 - mu/r, with the law's error dynamics re-derived; see controller/modes.py)" causality="parameter" variability="fixed" initial="exact">
      <String start="time"/>
    </ScalarVariable>
    <ScalarVariable name="range_update" valueReference="22" description="Scale the reference drag in flight by the filtered ratio of the reference's range to go to the vehicle's (target_downrange - downrange input)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="range_update_time_constant" valueReference="23" description="Time constant tau of the range-update filter" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="2.0" min="0.001" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="range_update_freeze_range" valueReference="24" description="The range-update scale is held once the range to go falls below this" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="3000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="target_downrange" valueReference="25" description="Downrange of the target (range update: range to go = target_downrange - downrange)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="723323.7832210179" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral" valueReference="26" description="Lateral logic: the bank's sign chosen by bank reversals that keep the target offset inside a velocity-scheduled corridor, the bank magnitude kept in [lateral_bank_margin, pi - lateral_bank_margin] (docs/lateral.md); off: the paper's law, bank magnitude only" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_corridor_low" valueReference="27" description="Corridor half-width at V &lt;= corridor_velocity_low (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="250.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_corridor_high" valueReference="28" description="Corridor half-width at V &gt;= corridor_velocity_high (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="7000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_corridor_velocity_low" valueReference="29" description="Velocity of the narrow end (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="503.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_corridor_velocity_high" valueReference="30" description="Velocity of the wide end (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="6750.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_corridor_exponent" valueReference="31" description="Shape p of the corridor in velocity (1: linear) (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1.0" min="0.1" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_reversal_min_interval" valueReference="32" description="Least time between two reversals (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="20.0" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_reversal_min_velocity" valueReference="33" description="No reversal at or below this velocity (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_reversal_max_swing" valueReference="34" description="A reversal needing a larger bank swing waits (unless the crossrange is critical) (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.5235987755982988" min="0.0" max="3.141592653589793"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_critical_corridor_factor" valueReference="35" description="Beyond this multiple of the corridor a reversal no longer waits for a cheap swing (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="2.0" min="1.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_bank_margin" valueReference="36" description="Bank magnitude kept in [m, pi - m] (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.17453292519943295" min="0.0" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="target_longitude" valueReference="37" description="Longitude of the target (lateral logic); the default is the range update's target, 12.2 deg downrange of the entry along the equator" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.2129301687433082" min="-6.283185307179586" max="6.283185307179586"/>
    </ScalarVariable>
    <ScalarVariable name="target_latitude" valueReference="38" description="Latitude of the target (lateral logic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0" min="-1.5707963267948966" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="planet_radius" valueReference="39" description="Reference radius r0 of the guidance's target geometry: the target offset is r0 asin(t . n)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="3397000.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bank_angle" valueReference="40" description="Commanded bank angle sigma = arccos(u), in [0, pi]; with lateral on, signed (+ turns right, towards east from north) by the lateral logic, in [-pi, pi]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="bank_cos" valueReference="41" description="Command u = cos(sigma), saturated to [-1, 1] (to [-cos m, cos m] with lateral on, m = lateral_bank_margin)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="bank_cos_unsaturated" valueReference="42" description="Guidance law output before saturation (the command is saturated when its magnitude exceeds 1)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="drag_ref" valueReference="43" description="Reference drag D*(t)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="drag_rate_ref" valueReference="44" description="Reference drag rate D*'(t)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s3"/>
    </ScalarVariable>
    <ScalarVariable name="drag_ddot_ref" valueReference="45" description="Reference drag second derivative D*''(t)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s4"/>
    </ScalarVariable>
    <ScalarVariable name="drag_error" valueReference="46" description="Drag tracking error x1 = D - D*" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="drag_rate_estimate" valueReference="47" description="Observer estimate of the drag rate, D*' + xh2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s3"/>
    </ScalarVariable>
    <ScalarVariable name="drag_error_estimate" valueReference="48" description="Observer state xh1 (estimate of x1)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="drag_rate_error_estimate" valueReference="49" description="Observer state xh2 (estimate of x2 = D' - D*')" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s3"/>
    </ScalarVariable>
    <ScalarVariable name="drag_rate_used" valueReference="50" description="Drag rate the law used: the estimate or the measurement" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s3"/>
    </ScalarVariable>
    <ScalarVariable name="range_scale" valueReference="51" description="Range-update scale k of the reference drag (1 without the update)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="specific_energy" valueReference="52" description="Specific energy E = V^2/2 - mu/r of the navigated state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m2/s2"/>
    </ScalarVariable>
    <ScalarVariable name="target_offset" valueReference="53" description="Lateral error delta = r0 asin(t . n): the target's distance from the velocity plane, positive to the left (from the longitude, latitude and heading inputs; about 0 when they are left at their start values)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="lateral_corridor" valueReference="54" description="Half-width d(V) of the lateral logic's corridor at this sample's velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="bank_reversals" valueReference="55" description="Bank reversals of the lateral logic so far (0 with lateral off)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="41" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="42" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="43" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="44" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="45" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="46" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="47" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="49" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="50" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="51" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="52" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="53" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="1 2 3 4 5 6 7 8 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
