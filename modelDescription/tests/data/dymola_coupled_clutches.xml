<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Modelica.Mechanics.Rotational.Examples.CoupledClutches"
  guid="{b6f5a5c3-6e1f-4f3b-9c1a-3f0e6e0c7c11}"
  description="Drive train with 3 dynamically coupled clutches"
  version="3.2.3"
  generationTool="Dymola Version 2022x (64-bit), 2021-10-08"
  generationDateAndTime="2022-03-14T09:21:47Z"
  variableNamingConvention="structured"
  numberOfEventIndicators="25">
  <ModelExchange
    modelIdentifier="CoupledClutches"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true">
    <SourceFiles>
      <File
        name="all.c"/>
    </SourceFiles>
  </ModelExchange>
  <CoSimulation
    modelIdentifier="CoupledClutches"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="1"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true">
    <SourceFiles>
      <File
        name="all.c"/>
    </SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit
      name="Hz">
      <BaseUnit
        s="-1"/>
    </Unit>
    <Unit
      name="N.m">
      <BaseUnit
        kg="1"
        m="2"
        s="-2"/>
    </Unit>
    <Unit
      name="kg.m2">
      <BaseUnit
        kg="1"
        m="2"/>
    </Unit>
    <Unit
      name="rad">
      <BaseUnit
        rad="1"/>
      <DisplayUnit
        name="deg"
        factor="57.2957795130823"/>
    </Unit>
    <Unit
      name="rad/s">
      <BaseUnit
        s="-1"
        rad="1"/>
      <DisplayUnit
        name="rev/min"
        factor="9.54929658551372"/>
    </Unit>
    <Unit
      name="rad/s2">
      <BaseUnit
        s="-2"
        rad="1"/>
    </Unit>
    <Unit
      name="s">
      <BaseUnit
        s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType
      name="Modelica.SIunits.Angle">
      <Real
        quantity="Angle"
        unit="rad"
        displayUnit="deg"/>
    </SimpleType>
    <SimpleType
      name="Modelica.SIunits.AngularVelocity">
      <Real
        quantity="AngularVelocity"
        unit="rad/s"/>
    </SimpleType>
    <SimpleType
      name="Modelica.SIunits.Frequency">
      <Real
        quantity="Frequency"
        unit="Hz"/>
    </SimpleType>
    <SimpleType
      name="Modelica.SIunits.Inertia">
      <Real
        quantity="MomentOfInertia"
        unit="kg.m2"
        min="0.0"/>
    </SimpleType>
    <SimpleType
      name="Modelica.SIunits.Time">
      <Real
        quantity="Time"
        unit="s"/>
    </SimpleType>
    <SimpleType
      name="Modelica.SIunits.Torque">
      <Real
        quantity="Torque"
        unit="N.m"/>
    </SimpleType>
    <SimpleType
      name="Modelica.Blocks.Types.Init">
      <Enumeration>
        <Item name="NoInit"
          value="1"
          description="No initialization (start values are used as guess values with fixed=false)"/>
        <Item name="SteadyState"
          value="2"
          description="Steady state initialization (derivatives of states are zero)"/>
        <Item name="InitialState"
          value="3"
          description="Initialization with initial states"/>
        <Item name="InitialOutput"
          value="4"
          description="Initialization with initial outputs (and steady state of the states if possible)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0.0"
    stopTime="1.5"
    tolerance="0.0001"/>
  <VendorAnnotations>
    <Tool
      name="Dymola">
      <ExportSettings
        translatedWith="Dymola Version 2022x"
        includeSource="false"
        exportLevel="binary"/>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <!-- Index for next variable = 1 -->
    <ScalarVariable
      name="freqHz"
      valueReference="16777216"
      description="frequency of sine function to invoke clutch1"
      causality="parameter"
      variability="tunable">
      <Real
        declaredType="Modelica.SIunits.Frequency"
        start="0.2"/>
    </ScalarVariable>
    <!-- Index for next variable = 2 -->
    <ScalarVariable
      name="T2"
      valueReference="16777217"
      description="time when clutch2 is invoked"
      causality="parameter"
      variability="fixed">
      <Real
        declaredType="Modelica.SIunits.Time"
        start="0.4"/>
    </ScalarVariable>
    <!-- Index for next variable = 3 -->
    <ScalarVariable
      name="J1.phi"
      valueReference="33554432"
      description="Absolute rotation angle of component"
      initial="exact">
      <Real
        declaredType="Modelica.SIunits.Angle"
        start="0.0"/>
      <Annotations>
        <Tool
          name="Dymola">
          <StateSelect value="prefer"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- Index for next variable = 4 -->
    <ScalarVariable
      name="J1.w"
      valueReference="33554433"
      description="Absolute angular velocity of component (= der(phi))"
      initial="exact">
      <Real
        declaredType="Modelica.SIunits.AngularVelocity"
        start="10.0"/>
    </ScalarVariable>
    <!-- Index for next variable = 5 -->
    <ScalarVariable
      name="der(J1.phi)"
      valueReference="587202560"
      description="der(Absolute rotation angle of component)">
      <Real
        unit="rad/s"
        derivative="3"/>
    </ScalarVariable>
    <!-- Index for next variable = 6 -->
    <ScalarVariable
      name="der(J1.w)"
      valueReference="587202561"
      description="der(Absolute angular velocity of component (= der(phi)))">
      <Real
        unit="rad/s2"
        derivative="4"/>
    </ScalarVariable>
    <!-- Index for next variable = 7 -->
    <ScalarVariable
      name="J1.J"
      valueReference="16777218"
      description="Moment of inertia"
      causality="parameter"
      variability="fixed">
      <Real
        declaredType="Modelica.SIunits.Inertia"
        start="1"/>
    </ScalarVariable>
    <!-- Index for next variable = 8 -->
    <ScalarVariable
      name="J1.flange_a.phi"
      valueReference="33554432"
      description="Absolute rotation angle of flange">
      <Real
        declaredType="Modelica.SIunits.Angle"/>
    </ScalarVariable>
    <!-- Index for next variable = 9 -->
    <ScalarVariable
      name="torque.tau"
      valueReference="352321536"
      description="Accelerating torque acting at flange (= -flange.tau)"
      causality="input">
      <Real
        declaredType="Modelica.SIunits.Torque"
        start="0.0"/>
    </ScalarVariable>
    <!-- Index for next variable = 10 -->
    <ScalarVariable
      name="J4_w"
      valueReference="335544320"
      description="Angular velocity of the last inertia"
      causality="output">
      <Real
        declaredType="Modelica.SIunits.AngularVelocity"/>
    </ScalarVariable>
    <!-- Index for next variable = 11 -->
    <ScalarVariable
      name="sin1.initType"
      valueReference="100663296"
      description="Type of initialization"
      causality="parameter"
      variability="fixed">
      <Enumeration
        declaredType="Modelica.Blocks.Types.Init"
        start="3"/>
    </ScalarVariable>
    <!-- Index for next variable = 12 -->
    <ScalarVariable
      name="clutch1.mode"
      valueReference="369098752"
      description="Mode of friction (-1 backward sliding, 0 stuck, 1 forward sliding, 2 inactive, 3 undefined)"
      variability="discrete"
      initial="calculated">
      <Integer
        min="-1"
        max="3"/>
    </ScalarVariable>
    <!-- Index for next variable = 13 -->
    <ScalarVariable
      name="clutch1.locked"
      valueReference="369098753"
      description="true, if clutch is locked"
      variability="discrete"
      initial="exact">
      <Boolean
        start="false"/>
    </ScalarVariable>
    <!-- Index for next variable = 14 -->
    <ScalarVariable
      name="clutch1.useHeatPort"
      valueReference="100663297"
      description="=true, if heatPort is enabled"
      variability="constant">
      <Boolean
        start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10"
        dependencies="4"
        dependenciesKind="fixed"/>
    </Outputs>
    <Derivatives>
      <Unknown index="5"
        dependencies="4"
        dependenciesKind="constant"/>
      <Unknown index="6"
        dependencies="3 4 9"
        dependenciesKind="dependent dependent fixed"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="5"
        dependencies="4"
        dependenciesKind="dependent"/>
      <Unknown index="6"
        dependencies="1 2 3 4 7 9"
        dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10"
        dependencies="4"
        dependenciesKind="dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
