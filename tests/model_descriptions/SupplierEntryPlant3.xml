<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EntryVehicle.Plant" instantiationToken="{c3e1f7a4-2b6d-4f80-9e15-7d4a0b8c6e21}"
  description="Mars entry vehicle, point mass; terminates at event.v_stop"
  generationTool="Supplier Modelica tool (hand-written C)" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="SupplierEntryPlant3" canHandleVariableCommunicationStepSize="true" hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="deg"><BaseUnit rad="1" factor="0.017453292519943295"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="km"><BaseUnit m="1" factor="1000.0"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m/s3"><BaseUnit m="1" s="-3"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Modelica.Units.SI.Angle" quantity="Angle" unit="rad" displayUnit="deg"/>
  </TypeDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="600.0" stepSize="0.05"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Float64 name="disp.rho" valueReference="21" causality="parameter" variability="fixed" start="1.0" description="Scale factor of the atmospheric density"/>
    <Float64 name="disp.Cd" valueReference="22" causality="parameter" variability="fixed" start="1.0" description="Scale factor of the drag coefficient"/>
    <Float64 name="disp.Cl" valueReference="23" causality="parameter" variability="fixed" start="1.0" description="Scale factor of the lift coefficient"/>
    <Float64 name="disp.mass" valueReference="24" causality="parameter" variability="fixed" start="1.0" description="Scale factor of the vehicle mass"/>
    <Float64 name="event.v_stop" valueReference="25" causality="parameter" variability="fixed" unit="m/s" start="503.0" description="Velocity at which the simulation terminates"/>
    <Float64 name="bank.phi" valueReference="1" causality="input" variability="continuous" unit="deg" start="0.0" description="Bank angle command"/>
    <Float64 name="pos.h" valueReference="12" causality="output" variability="continuous" initial="calculated" unit="km" description="Altitude above the reference sphere"/>
    <Float64 name="pos.r" valueReference="11" causality="output" variability="continuous" initial="calculated" unit="m" description="Radius from the planet centre"/>
    <Float64 name="vel.V" valueReference="14" causality="output" variability="continuous" initial="calculated" unit="m/s" description="Planet-relative speed"/>
    <Float64 name="vel.gamma" valueReference="15" causality="output" variability="continuous" initial="calculated" unit="deg" description="Flight path angle"/>
    <Float64 name="pos.lon" valueReference="16" causality="output" variability="continuous" initial="calculated" declaredType="Modelica.Units.SI.Angle" description="Longitude"/>
    <Float64 name="pos.lat" valueReference="17" causality="output" variability="continuous" initial="calculated" declaredType="Modelica.Units.SI.Angle" description="Latitude"/>
    <Float64 name="heading" valueReference="18" causality="output" variability="continuous" initial="calculated" declaredType="Modelica.Units.SI.Angle" description="Heading angle from north"/>
    <Float64 name="range.down" valueReference="19" causality="output" variability="continuous" initial="calculated" unit="km" description="Downrange distance from the entry point"/>
    <Float64 name="accel.drag" valueReference="5" causality="output" variability="continuous" initial="calculated" unit="m/s2" description="Drag acceleration"/>
    <Float64 name="accel.lift" valueReference="6" causality="output" variability="continuous" initial="calculated" unit="m/s2" description="Lift acceleration"/>
    <Float64 name="accel.dragRate" valueReference="7" causality="output" variability="continuous" initial="calculated" unit="m/s3" description="Time derivative of the drag acceleration"/>
    <Float64 name="atm.rho" valueReference="8" causality="output" variability="continuous" initial="calculated" unit="kg/m3" description="Atmospheric density"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="12"/>
    <Output valueReference="11"/>
    <Output valueReference="14"/>
    <Output valueReference="15"/>
    <Output valueReference="16"/>
    <Output valueReference="17"/>
    <Output valueReference="18"/>
    <Output valueReference="19"/>
    <Output valueReference="5"/>
    <Output valueReference="6"/>
    <Output valueReference="7"/>
    <Output valueReference="8"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
  </ModelStructure>
</fmiModelDescription>
