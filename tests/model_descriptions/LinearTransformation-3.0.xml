<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="LinearTransformation" instantiationToken="{1d606dac-4d69-92d5-1654-7bcd0b5639b2}" description="A connection's linear transformation y = factor * u + offset as a component (native C)" generationTool="entry-cosim native build (C, FMI 3.0 headers)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="LinearTransformation" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesIntermediateUpdate="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1000.0" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="4" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="u" valueReference="0" description="Input u" causality="input" variability="continuous" start="0.0"/>
    <Float64 name="factor" valueReference="1" description="y = factor * u + offset" causality="parameter" variability="fixed" start="1.0"/>
    <Float64 name="offset" valueReference="2" description="y = factor * u + offset" causality="parameter" variability="fixed" start="0.0"/>
    <Float64 name="y" valueReference="3" description="Output y = factor * u + offset" causality="output" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="0" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="3"/>
  </ModelStructure>
</fmiModelDescription>
