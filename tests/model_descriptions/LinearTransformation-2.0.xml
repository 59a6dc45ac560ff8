<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="LinearTransformation" guid="{6e2479fa-c2e7-5899-01e6-8cf673d9947e}" description="A connection's linear transformation y = factor * u + offset as a component (native C)" generationTool="entry-cosim native build (C, FMI 2.0 headers)" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="LinearTransformation" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="instance.c"/>
      <File name="fmi2_glue.c"/>
      <File name="model.c"/>
    </SourceFiles>
  </CoSimulation>
  <DefaultExperiment startTime="0.0" stopTime="1000.0" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" description="Input u" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="factor" valueReference="1" description="y = factor * u + offset" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="offset" valueReference="2" description="y = factor * u + offset" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="3" description="Output y = factor * u + offset" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="1" dependenciesKind="dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
