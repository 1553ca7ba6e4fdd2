<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Manipulator" instantiationToken="{77eaaa18-0f7d-f8a0-8308-ffc58a43e01b}" description="Rotational-prismatic manipulator in a vertical plane: a rotating arm and an arm sliding along it" generationTool="fmu-core 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Manipulator" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="Manipulator" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="2" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Solver" description="Integration method used inside fmi3DoStep">
      <Item name="dopri5" value="1" description="Dormand-Prince 5(4), adaptive step size with error control (6 evaluations per step)"/>
      <Item name="dop853" value="2" description="Dormand-Prince 8(5,3) after Hairer&apos;s DOP853, adaptive step size with error control (12 evaluations per step), cheapest at tight tolerances and long steps"/>
      <Item name="rk4" value="3" description="Classical Runge-Kutta 4 at a fixed internal step of at most fixed_step, no error control"/>
      <Item name="auto" value="4" description="The default: adaptive step size with error control; a step that must land on the next communication point (inputs were set) takes the embedded pair that needs the fewest evaluations at the step sizes the error control proposes, Ralston 3(2) (2 per step and 1 where the next step starts: no derivative at the end of the step), Bogacki-Shampine 3(2) (3 per step), dopri5 or dop853, and the others dop853"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialization, steps, resets and termination"/>
    <Category name="logStatusWarning" description="Calls that returned fmi3Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi3Discard"/>
    <Category name="logStatusError" description="Calls that returned fmi3Error"/>
    <Category name="logStatusFatal" description="Calls that returned fmi3Fatal"/>
    <Category name="logFmiCall" description="Every call of an FMI function, with its arguments"/>
    <Category name="logAll" description="Everything above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" tolerance="0.00000001" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000000002" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="m1" valueReference="0" description="Mass of arm 1" causality="parameter" variability="fixed" initial="exact" unit="kg" start="1"/>
    <Float64 name="m2" valueReference="1" description="Mass of arm 2" causality="parameter" variability="fixed" initial="exact" unit="kg" start="0.5"/>
    <Float64 name="l1" valueReference="2" description="Distance from the joint to the centre of mass of arm 1" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.5"/>
    <Float64 name="Izz1" valueReference="3" description="Moment of inertia of arm 1 about its centre of mass" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.08333333333333333"/>
    <Float64 name="Izz2" valueReference="4" description="Moment of inertia of arm 2 about its centre of mass" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.006666666666666668"/>
    <Float64 name="g" valueReference="5" description="Gravitational acceleration (along -y of the base frame)" causality="parameter" variability="fixed" initial="exact" unit="m/s2" start="9.81"/>
    <Float64 name="tau1" valueReference="10" description="Torque at the joint of arm 1" causality="input" variability="continuous" unit="N.m" start="0"/>
    <Float64 name="tau2" valueReference="11" description="Force on arm 2 along arm 1" causality="input" variability="continuous" unit="N" start="0"/>
    <Float64 name="q1" valueReference="20" description="Angle of arm 1 from the base x axis" causality="output" variability="continuous" initial="exact" unit="rad" displayUnit="deg" start="0" nominal="1"/>
    <Float64 name="q2" valueReference="21" description="Distance from the joint to the centre of mass of arm 2" causality="output" variability="continuous" initial="exact" unit="m" start="0.6" nominal="1"/>
    <Float64 name="dq1" valueReference="22" description="Angular velocity of arm 1" causality="output" variability="continuous" initial="exact" unit="rad/s" displayUnit="deg/s" start="0" nominal="1"/>
    <Float64 name="dq2" valueReference="23" description="Sliding velocity of arm 2" causality="output" variability="continuous" initial="exact" unit="m/s" start="0" nominal="1"/>
    <Float64 name="der(q1)" valueReference="30" description="Time derivative of q1" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s" derivative="20"/>
    <Float64 name="der(q2)" valueReference="31" description="Time derivative of q2" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="21"/>
    <Float64 name="der(dq1)" valueReference="32" description="Time derivative of dq1" causality="local" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2" derivative="22"/>
    <Float64 name="der(dq2)" valueReference="33" description="Time derivative of dq2" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="23"/>
    <Float64 name="kinetic_energy" valueReference="40" description="Kinetic energy T = 1/2 q&apos;^T M(q) q&apos;" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="potential_energy" valueReference="41" description="Potential energy U = (m1 l1 + m2 q2) g sin q1" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="energy" valueReference="42" description="Total energy T + U" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="power" valueReference="43" description="Power of the inputs dq1 tau1 + dq2 tau2 (= dE/dt)" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Enumeration name="solver" valueReference="1000000000" description="Integrator inside fmi3DoStep; the adaptive ones keep the local error below the experiment&apos;s relative tolerance (fmi3EnterInitializationMode, else the DefaultExperiment tolerance) times (nominal + |x|) of each state" causality="parameter" variability="fixed" initial="exact" declaredType="Solver" start="4"/>
    <Float64 name="fixed_step" valueReference="1000000001" description="Largest internal step of the fixed-step method (rk4), shortened to land exactly on each communication point; must be finite and &gt; 0" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="20" dependencies="20" dependenciesKind="constant"/>
    <Output valueReference="21" dependencies="21" dependenciesKind="constant"/>
    <Output valueReference="22" dependencies="22" dependenciesKind="constant"/>
    <Output valueReference="23" dependencies="23" dependenciesKind="constant"/>
    <Output valueReference="40" dependencies="21 22 23" dependenciesKind="dependent dependent dependent"/>
    <Output valueReference="41" dependencies="20 21" dependenciesKind="dependent dependent"/>
    <Output valueReference="42" dependencies="20 21 22 23" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="43" dependencies="10 11 22 23" dependenciesKind="dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="30" dependencies="22" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="31" dependencies="23" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="32" dependencies="10 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="33" dependencies="11 20 21 22" dependenciesKind="dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="30" dependencies="22" dependenciesKind="constant"/>
    <InitialUnknown valueReference="31" dependencies="23" dependenciesKind="constant"/>
    <InitialUnknown valueReference="32" dependencies="0 1 2 3 4 5 10 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="33" dependencies="1 5 11 20 21 22" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="40" dependencies="0 1 2 3 4 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="41" dependencies="0 1 2 5 20 21" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="42" dependencies="0 1 2 3 4 5 20 21 22 23" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="43" dependencies="10 11 22 23" dependenciesKind="dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
