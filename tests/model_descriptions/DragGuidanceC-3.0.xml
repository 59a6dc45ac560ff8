<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="DragGuidanceC" instantiationToken="{cde4ff9a-174e-629b-c459-5a3301b85ef4}" description="ISS drag-tracking entry guidance (bank-angle magnitude) with a high-gain observer of the drag rate (native C)" generationTool="entry-cosim native build (C, FMI 3.0 headers)" variableNamingConvention="flat">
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
    <Float64 name="time" valueReference="36" causality="independent" variability="continuous" description="Simulation time" unit="s"/>
    <Float64 name="drag_accel" valueReference="0" description="Measured drag acceleration D" causality="input" variability="continuous" unit="m/s2" start="0.0"/>
    <Float64 name="lift_accel" valueReference="1" description="Measured lift acceleration L" causality="input" variability="continuous" unit="m/s2" start="0.0"/>
    <Float64 name="velocity" valueReference="2" description="Navigated speed V" causality="input" variability="continuous" unit="m/s" start="6750.0"/>
    <Float64 name="flight_path_angle" valueReference="3" description="Navigated flight-path angle gamma" causality="input" variability="continuous" unit="rad" start="-0.25132741228718347"/>
    <Float64 name="radius" valueReference="4" description="Navigated radial distance r" causality="input" variability="continuous" unit="m" start="3523100.0"/>
    <Float64 name="drag_rate" valueReference="5" description="Measured drag rate dD/dt; used only when drag_rate_source is 'measured'" causality="input" variability="continuous" unit="m/s3" start="0.0"/>
    <Float64 name="downrange" valueReference="6" description="Navigated downrange S along the entry great circle; used only when range_update is on" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="eps0" valueReference="7" description="Guidance gain epsilon_0 (closed loop x1'' = -(a/eps0^2) x1 - (b/eps0) x1')" causality="parameter" variability="fixed" unit="s" min="0.0" start="5.0"/>
    <Float64 name="a" valueReference="8" description="Guidance gain a" causality="parameter" variability="fixed" unit="1" min="0.0" start="1.982"/>
    <Float64 name="b" valueReference="9" description="Guidance gain b" causality="parameter" variability="fixed" unit="1" min="0.0" start="3.0"/>
    <Float64 name="l1" valueReference="10" description="Observer gain l1" causality="parameter" variability="fixed" unit="1" min="0.0" start="2.0"/>
    <Float64 name="l2" valueReference="11" description="Observer gain l2" causality="parameter" variability="fixed" unit="1" min="0.0" start="1.0"/>
    <Float64 name="eps" valueReference="12" description="Observer gain epsilon (observer poles at the roots of s^2 + (l1/eps) s + l2/eps^2)" causality="parameter" variability="fixed" unit="s" min="0.0" start="0.481"/>
    <Float64 name="scale_height" valueReference="13" description="Scale height h_s of the guidance's atmosphere model" causality="parameter" variability="fixed" unit="m" min="0.0" start="9354.5"/>
    <Float64 name="mu" valueReference="14" description="Gravitational parameter of the guidance's gravity model" causality="parameter" variability="fixed" unit="m3/s2" min="0.0" start="42828000000000.0"/>
    <Float64 name="drag_average_period" valueReference="15" description="Window P of an integrating accelerometer, when the drag and lift inputs are their means over [t - P, t] (velocity increments / P): the guidance brings them forward to t with its own drag-rate estimate, D = mean + D' P/2 - D*'' P^2/6, before the law and the observer use them. 0: the inputs are instantaneous" causality="parameter" variability="fixed" unit="s" min="0.0" start="0.0"/>
    <String name="drag_rate_source" valueReference="16" description="Drag rate fed to the guidance law: 'observer' (high-gain observer estimate) or 'measured' (the drag_rate input: the paper's state-feedback case)" causality="parameter" variability="fixed">
      <Start value="observer"/>
    </String>
    <String name="observer_discretization" valueReference="17" description="Observer update over one sample period: 'exact' (zero-order-hold equivalent), 'euler' or 'rk4'" causality="parameter" variability="fixed">
      <Start value="exact"/>
    </String>
    <String name="indexing" valueReference="18" description="Independent variable of the reference drag: 'time' (the paper's D*(t)) or 'energy' (D*(E), E = V^2/2 - mu/r, with the law's error dynamics re-derived; see controller/modes.py)" causality="parameter" variability="fixed">
      <Start value="time"/>
    </String>
    <Boolean name="range_update" valueReference="19" description="Scale the reference drag in flight by the filtered ratio of the reference's range to go to the vehicle's (target_downrange - downrange input)" causality="parameter" variability="fixed" start="false"/>
    <Float64 name="range_update_time_constant" valueReference="20" description="Time constant tau of the range-update filter" causality="parameter" variability="fixed" unit="s" min="0.001" max="10000.0" start="2.0"/>
    <Float64 name="range_update_freeze_range" valueReference="21" description="The range-update scale is held once the range to go falls below this" causality="parameter" variability="fixed" unit="m" min="0.0" max="1000000.0" start="3000.0"/>
    <Float64 name="target_downrange" valueReference="22" description="Downrange of the target (range update: range to go = target_downrange - downrange)" causality="parameter" variability="fixed" unit="m" min="0.0" start="723323.7832210179"/>
    <Float64 name="bank_angle" valueReference="23" description="Commanded bank angle sigma = arccos(u), in [0, pi]" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="bank_cos" valueReference="24" description="Command u = cos(sigma), saturated to [-1, 1]" causality="output" variability="continuous" unit="1"/>
    <Float64 name="bank_cos_unsaturated" valueReference="25" description="Guidance law output before saturation (the command is saturated when its magnitude exceeds 1)" causality="output" variability="continuous" unit="1"/>
    <Float64 name="drag_ref" valueReference="26" description="Reference drag D*(t)" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="drag_rate_ref" valueReference="27" description="Reference drag rate D*'(t)" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="drag_ddot_ref" valueReference="28" description="Reference drag second derivative D*''(t)" causality="output" variability="continuous" unit="m/s4"/>
    <Float64 name="drag_error" valueReference="29" description="Drag tracking error x1 = D - D*" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="drag_rate_estimate" valueReference="30" description="Observer estimate of the drag rate, D*' + xh2" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="drag_error_estimate" valueReference="31" description="Observer state xh1 (estimate of x1)" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="drag_rate_error_estimate" valueReference="32" description="Observer state xh2 (estimate of x2 = D' - D*')" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="drag_rate_used" valueReference="33" description="Drag rate the law used: the estimate or the measurement" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="range_scale" valueReference="34" description="Range-update scale k of the reference drag (1 without the update)" causality="output" variability="continuous" unit="1"/>
    <Float64 name="specific_energy" valueReference="35" description="Specific energy E = V^2/2 - mu/r of the navigated state" causality="output" variability="continuous" unit="m2/s2"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="23" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="24" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="25" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="26" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="27" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="28" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="29" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="30" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="31" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="32" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="33" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="34" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="35" dependencies="0 1 2 3 4 5 6" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="34"/>
    <InitialUnknown valueReference="35"/>
  </ModelStructure>
</fmiModelDescription>
