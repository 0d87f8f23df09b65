<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="BouncingBall"
  guid="{9d5e1f56-6c16-4d52-8ef8-0e5fa0a6b1c7}"
  description=""
  generationTool="OpenModelica Compiler OMCompiler v1.21.0"
  generationDateAndTime="2023-06-02T14:05:11Z"
  variableNamingConvention="structured"
  numberOfEventIndicators="1">
  <ModelExchange
    modelIdentifier="BouncingBall">
    <SourceFiles>
      <File name="BouncingBall.c" />
      <File name="BouncingBall_functions.c" />
      <File name="BouncingBall_records.c" />
    </SourceFiles>
  </ModelExchange>
  <CoSimulation
    modelIdentifier="BouncingBall"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously = "false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="false"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="BouncingBall.c" />
      <File name="BouncingBall_functions.c" />
      <File name="BouncingBall_records.c" />
    </SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1" />
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1" />
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2" />
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="logEvents" />
    <Category name="logSingularLinearSystems" description="logSingularLinearSystems" />
    <Category name="logNonlinearSystems" description="logNonlinearSystems" />
    <Category name="logDynamicStateSelection" description="logDynamicStateSelection" />
    <Category name="logStatusWarning" description="logStatusWarning" />
    <Category name="logStatusDiscard" description="logStatusDiscard" />
    <Category name="logStatusError" description="logStatusError" />
    <Category name="logStatusFatal" description="logStatusFatal" />
    <Category name="logStatusPending" description="logStatusPending" />
    <Category name="logAll" description="logAll" />
    <Category name="logFmi2Call" description="logFmi2Call" />
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="3.0" tolerance="1e-06" stepSize="0.006"/>
  <ModelVariables>
  <!-- Index of variable = "1" -->
  <ScalarVariable
    name="h"
    valueReference="0"
    description="height of ball"
    variability="continuous"
    causality="output"
    initial="exact">
    <Real start="1.0" unit="m"/>
  </ScalarVariable>
  <!-- Index of variable = "2" -->
  <ScalarVariable
    name="v"
    valueReference="1"
    description="velocity of ball"
    variability="continuous"
    causality="local"
    initial="exact">
    <Real start="0.0" unit="m/s"/>
  </ScalarVariable>
  <!-- Index of variable = "3" -->
  <ScalarVariable
    name="der(h)"
    valueReference="2"
    description="der(height of ball)"
    variability="continuous"
    causality="local"
    initial="calculated">
    <Real derivative="1" unit="m/s"/>
  </ScalarVariable>
  <!-- Index of variable = "4" -->
  <ScalarVariable
    name="der(v)"
    valueReference="3"
    description="der(velocity of ball)"
    variability="continuous"
    causality="local"
    initial="calculated">
    <Real derivative="2" unit="m/s2"/>
  </ScalarVariable>
  <!-- Index of variable = "5" -->
  <ScalarVariable
    name="v_new"
    valueReference="4"
    variability="discrete"
    causality="local"
    initial="exact">
    <Real start="0.0" unit="m/s"/>
  </ScalarVariable>
  <!-- Index of variable = "6" -->
  <ScalarVariable
    name="e"
    valueReference="5"
    description="coefficient of restitution"
    variability="fixed"
    causality="parameter"
    initial="exact">
    <Real start="0.7"/>
  </ScalarVariable>
  <!-- Index of variable = "7" -->
  <ScalarVariable
    name="g"
    valueReference="6"
    description="gravity acceleration"
    variability="fixed"
    causality="parameter"
    initial="exact">
    <Real start="9.81" unit="m/s2"/>
  </ScalarVariable>
  <!-- Index of variable = "8" -->
  <ScalarVariable
    name="flying"
    valueReference="0"
    description="true, if ball is flying"
    variability="discrete"
    causality="local"
    initial="exact">
    <Boolean start="1"/>
  </ScalarVariable>
  <!-- Index of variable = "9" -->
  <ScalarVariable
    name="impact"
    valueReference="1"
    variability="discrete"
    causality="local"
    initial="exact">
    <Boolean start="0"/>
  </ScalarVariable>
  <!-- Index of variable = "10" -->
  <ScalarVariable
    name="foo"
    valueReference="0"
    variability="discrete"
    causality="local"
    initial="exact">
    <Integer start="0"/>
  </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies="" dependenciesKind="" />
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies="2" dependenciesKind="dependent" />
      <Unknown index="4" dependencies="" dependenciesKind="" />
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies="2" dependenciesKind="dependent" />
      <Unknown index="4" dependencies="7" dependenciesKind="dependent" />
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
