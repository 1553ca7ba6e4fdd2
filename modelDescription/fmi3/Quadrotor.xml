<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Quadrotor" instantiationToken="{908a3101-13b6-c798-6e25-8abc5944adb3}" description="Quadrotor rigid body driven by four rotor thrusts and torques; attitude integrated as a unit quaternion" generationTool="fmu-core 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Quadrotor" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="Quadrotor" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="2" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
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
  <DefaultExperiment startTime="0" stopTime="10" tolerance="0.00000001" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000000002" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="m" valueReference="0" description="Mass" causality="parameter" variability="fixed" initial="exact" unit="kg" start="0.5"/>
    <Float64 name="L" valueReference="1" description="Arm length: distance from the centre of mass to each rotor axis" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.17"/>
    <Float64 name="g" valueReference="2" description="Gravitational acceleration (along -z)" causality="parameter" variability="fixed" initial="exact" unit="m/s2" start="9.81"/>
    <Float64 name="J_diagonal" valueReference="3" description="Diagonal of the inertia matrix J (body axes, about the centre of mass): J_xx, J_yy, J_zz" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0.00365 0.00368 0.00703">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="J_off_diagonal" valueReference="6" description="Off-diagonal entries of the symmetric inertia matrix J: J_xy, J_xz, J_yz" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" start="0 0 0">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="F1" valueReference="10" description="Rotor thrust along body z" causality="input" variability="continuous" unit="N" start="1.22625"/>
    <Float64 name="F2" valueReference="11" description="Rotor thrust along body z" causality="input" variability="continuous" unit="N" start="1.22625"/>
    <Float64 name="F3" valueReference="12" description="Rotor thrust along body z" causality="input" variability="continuous" unit="N" start="1.22625"/>
    <Float64 name="F4" valueReference="13" description="Rotor thrust along body z" causality="input" variability="continuous" unit="N" start="1.22625"/>
    <Float64 name="T1" valueReference="14" description="Rotor reaction torque about body z" causality="input" variability="continuous" unit="N.m" start="0"/>
    <Float64 name="T2" valueReference="15" description="Rotor reaction torque about body z" causality="input" variability="continuous" unit="N.m" start="0"/>
    <Float64 name="T3" valueReference="16" description="Rotor reaction torque about body z" causality="input" variability="continuous" unit="N.m" start="0"/>
    <Float64 name="T4" valueReference="17" description="Rotor reaction torque about body z" causality="input" variability="continuous" unit="N.m" start="0"/>
    <Float64 name="x" valueReference="20" description="Position of the centre of mass, inertial x" causality="output" variability="continuous" initial="exact" unit="m" start="0" nominal="1"/>
    <Float64 name="y" valueReference="21" description="Position of the centre of mass, inertial y" causality="output" variability="continuous" initial="exact" unit="m" start="0" nominal="1"/>
    <Float64 name="z" valueReference="22" description="Position of the centre of mass, inertial z (up)" causality="output" variability="continuous" initial="exact" unit="m" start="0" nominal="1"/>
    <Float64 name="vx" valueReference="23" description="Velocity, inertial x" causality="output" variability="continuous" initial="exact" unit="m/s" start="0" nominal="1"/>
    <Float64 name="vy" valueReference="24" description="Velocity, inertial y" causality="output" variability="continuous" initial="exact" unit="m/s" start="0" nominal="1"/>
    <Float64 name="vz" valueReference="25" description="Velocity, inertial z" causality="output" variability="continuous" initial="exact" unit="m/s" start="0" nominal="1"/>
    <Float64 name="omega_x" valueReference="29" description="Angular velocity, body x" causality="output" variability="continuous" initial="exact" unit="rad/s" displayUnit="deg/s" start="0" nominal="1"/>
    <Float64 name="omega_y" valueReference="30" description="Angular velocity, body y" causality="output" variability="continuous" initial="exact" unit="rad/s" displayUnit="deg/s" start="0" nominal="1"/>
    <Float64 name="omega_z" valueReference="31" description="Angular velocity, body z" causality="output" variability="continuous" initial="exact" unit="rad/s" displayUnit="deg/s" start="0" nominal="1"/>
    <Float64 name="quaternion_w" valueReference="32" description="Attitude quaternion (unit), scalar part" causality="local" variability="continuous" initial="calculated" unit="1" nominal="1"/>
    <Float64 name="quaternion_x" valueReference="33" description="Attitude quaternion (unit), x part" causality="local" variability="continuous" initial="calculated" unit="1" nominal="1"/>
    <Float64 name="quaternion_y" valueReference="34" description="Attitude quaternion (unit), y part" causality="local" variability="continuous" initial="calculated" unit="1" nominal="1"/>
    <Float64 name="quaternion_z" valueReference="35" description="Attitude quaternion (unit), z part" causality="local" variability="continuous" initial="calculated" unit="1" nominal="1"/>
    <Float64 name="der(x)" valueReference="50" description="Time derivative of x" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="20"/>
    <Float64 name="der(y)" valueReference="51" description="Time derivative of y" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="21"/>
    <Float64 name="der(z)" valueReference="52" description="Time derivative of z" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="22"/>
    <Float64 name="der(vx)" valueReference="53" description="Time derivative of vx" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="23"/>
    <Float64 name="der(vy)" valueReference="54" description="Time derivative of vy" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="24"/>
    <Float64 name="der(vz)" valueReference="55" description="Time derivative of vz" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="25"/>
    <Float64 name="der(omega_x)" valueReference="59" description="Time derivative of omega_x" causality="local" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2" derivative="29"/>
    <Float64 name="der(omega_y)" valueReference="60" description="Time derivative of omega_y" causality="local" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2" derivative="30"/>
    <Float64 name="der(omega_z)" valueReference="61" description="Time derivative of omega_z" causality="local" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2" derivative="31"/>
    <Float64 name="der(quaternion_w)" valueReference="62" description="Time derivative of quaternion_w" causality="local" variability="continuous" initial="calculated" unit="1/s" derivative="32"/>
    <Float64 name="der(quaternion_x)" valueReference="63" description="Time derivative of quaternion_x" causality="local" variability="continuous" initial="calculated" unit="1/s" derivative="33"/>
    <Float64 name="der(quaternion_y)" valueReference="64" description="Time derivative of quaternion_y" causality="local" variability="continuous" initial="calculated" unit="1/s" derivative="34"/>
    <Float64 name="der(quaternion_z)" valueReference="65" description="Time derivative of quaternion_z" causality="local" variability="continuous" initial="calculated" unit="1/s" derivative="35"/>
    <Float64 name="alpha" valueReference="26" description="Z-X-Y Euler angle about inertial z (yaw); sets the initial attitude" causality="output" variability="continuous" initial="exact" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="beta" valueReference="27" description="Z-X-Y Euler angle about the intermediate x (roll), in [-pi/2, pi/2]; sets the initial attitude" causality="output" variability="continuous" initial="exact" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="gamma" valueReference="28" description="Z-X-Y Euler angle about body y (pitch); sets the initial attitude" causality="output" variability="continuous" initial="exact" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="R" valueReference="70" description="Rotation matrix R_b^i (body to inertial axes), row by row" causality="output" variability="continuous" initial="calculated" unit="1">
      <Dimension start="3"/>
      <Dimension start="3"/>
    </Float64>
    <Float64 name="kinetic_energy" valueReference="80" description="Kinetic energy 1/2 m v.v + 1/2 omega^T J omega" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="potential_energy" valueReference="81" description="Potential energy m g z" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="energy" valueReference="82" description="Total energy" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Enumeration name="solver" valueReference="1000000000" description="Integrator inside fmi3DoStep; the adaptive ones keep the local error below the experiment&apos;s relative tolerance (fmi3EnterInitializationMode, else the DefaultExperiment tolerance) times (nominal + |x|) of each state" causality="parameter" variability="fixed" initial="exact" declaredType="Solver" start="4"/>
    <Float64 name="fixed_step" valueReference="1000000001" description="Largest internal step of the fixed-step method (rk4), shortened to land exactly on each communication point; must be finite and &gt; 0" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="20" dependencies="20" dependenciesKind="constant"/>
    <Output valueReference="21" dependencies="21" dependenciesKind="constant"/>
    <Output valueReference="22" dependencies="22" dependenciesKind="constant"/>
    <Output valueReference="23" dependencies="23" dependenciesKind="constant"/>
    <Output valueReference="24" dependencies="24" dependenciesKind="constant"/>
    <Output valueReference="25" dependencies="25" dependenciesKind="constant"/>
    <Output valueReference="29" dependencies="29" dependenciesKind="constant"/>
    <Output valueReference="30" dependencies="30" dependenciesKind="constant"/>
    <Output valueReference="31" dependencies="31" dependenciesKind="constant"/>
    <Output valueReference="26" dependencies="32 33 34 35" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="27" dependencies="32 33 34 35" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="28" dependencies="32 33 34 35" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="70" dependencies="32 33 34 35" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="80" dependencies="23 24 25 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="81" dependencies="22" dependenciesKind="dependent"/>
    <Output valueReference="82" dependencies="22 23 24 25 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="50" dependencies="23" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="51" dependencies="24" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="52" dependencies="25" dependenciesKind="constant"/>
    <ContinuousStateDerivative valueReference="53" dependencies="10 11 12 13 32 33 34 35" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="54" dependencies="10 11 12 13 32 33 34 35" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="55" dependencies="10 11 12 13 32 33 34 35" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="59" dependencies="10 11 12 13 14 15 16 17 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="60" dependencies="10 11 12 13 14 15 16 17 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="61" dependencies="10 11 12 13 14 15 16 17 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="62" dependencies="29 30 31 32 33 34 35" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="63" dependencies="29 30 31 32 33 34 35" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="64" dependencies="29 30 31 32 33 34 35" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="65" dependencies="29 30 31 32 33 34 35" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="32" dependencies="26 27 28" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="33" dependencies="26 27 28" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="34" dependencies="26 27 28" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="35" dependencies="26 27 28" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="50" dependencies="23" dependenciesKind="constant"/>
    <InitialUnknown valueReference="51" dependencies="24" dependenciesKind="constant"/>
    <InitialUnknown valueReference="52" dependencies="25" dependenciesKind="constant"/>
    <InitialUnknown valueReference="53" dependencies="0 10 11 12 13 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="54" dependencies="0 10 11 12 13 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="55" dependencies="0 2 10 11 12 13 26 27 28" dependenciesKind="dependent constant dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="59" dependencies="1 3 6 10 11 12 13 14 15 16 17 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="60" dependencies="1 3 6 10 11 12 13 14 15 16 17 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="61" dependencies="1 3 6 10 11 12 13 14 15 16 17 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="62" dependencies="29 30 31 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="63" dependencies="29 30 31 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="64" dependencies="29 30 31 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="65" dependencies="29 30 31 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="70" dependencies="26 27 28" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="80" dependencies="0 3 6 23 24 25 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="81" dependencies="0 2 22" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="82" dependencies="0 2 3 6 22 23 24 25 29 30 31" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
