<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="QuadrotorController" instantiationToken="{f3fd1298-41f6-29bc-2e57-0a81e6e977d3}" description="Position and attitude controller for the quadrotor after Mellinger and Kumar: rotor thrusts and torques from position, attitude and yaw errors" generationTool="fmu-core 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="QuadrotorController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="QuadrotorController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="2" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="N.m">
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
  <DefaultExperiment startTime="0" stopTime="10" tolerance="0.00000001" stepSize="0.005"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000000002" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="m" valueReference="0" description="Mass of the vehicle (as in the plant)" causality="parameter" variability="fixed" initial="exact" unit="kg" start="0.5"/>
    <Float64 name="g" valueReference="1" description="Gravitational acceleration, along -z (as in the plant)" causality="parameter" variability="fixed" initial="exact" unit="m/s2" start="9.81"/>
    <Float64 name="L" valueReference="2" description="Arm length (as in the plant)" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.17"/>
    <Float64 name="rotor_torque_coefficient" valueReference="3" description="k_M / k_F: rotor reaction torque per unit thrust, T_i = k_M / k_F F_i" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.024416517055655295"/>
    <Float64 name="max_rotor_thrust" valueReference="4" description="Largest thrust of one rotor; each F_i is limited to [0, max_rotor_thrust]" causality="parameter" variability="fixed" initial="exact" unit="N" start="12.532499999999999"/>
    <Float64 name="kp_xy" valueReference="5" description="Position gain, horizontal" causality="parameter" variability="fixed" initial="exact" unit="N/m" start="2"/>
    <Float64 name="kd_xy" valueReference="6" description="Velocity gain, horizontal" causality="parameter" variability="fixed" initial="exact" unit="N.s/m" start="1.8"/>
    <Float64 name="kp_z" valueReference="7" description="Position gain, vertical" causality="parameter" variability="fixed" initial="exact" unit="N/m" start="2"/>
    <Float64 name="kd_z" valueReference="8" description="Velocity gain, vertical" causality="parameter" variability="fixed" initial="exact" unit="N.s/m" start="1.8"/>
    <Float64 name="kR_xy" valueReference="9" description="Attitude gain, roll and pitch" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="1.46"/>
    <Float64 name="kw_xy" valueReference="10" description="Angular-velocity gain, roll and pitch" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" start="0.117"/>
    <Float64 name="kR_z" valueReference="11" description="Attitude gain, yaw" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" start="0.7"/>
    <Float64 name="kw_z" valueReference="12" description="Angular-velocity gain, yaw" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" start="0.11"/>
    <Float64 name="x" valueReference="20" description="Position, inertial x (from the plant)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="y" valueReference="21" description="Position, inertial y (from the plant)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="z" valueReference="22" description="Position, inertial z, up (from the plant)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="vx" valueReference="23" description="Velocity, inertial x (from the plant)" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="vy" valueReference="24" description="Velocity, inertial y (from the plant)" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="vz" valueReference="25" description="Velocity, inertial z (from the plant)" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="R11" valueReference="26" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="1"/>
    <Float64 name="R12" valueReference="27" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="0"/>
    <Float64 name="R13" valueReference="28" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="0"/>
    <Float64 name="R21" valueReference="29" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="0"/>
    <Float64 name="R22" valueReference="30" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="1"/>
    <Float64 name="R23" valueReference="31" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="0"/>
    <Float64 name="R31" valueReference="32" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="0"/>
    <Float64 name="R32" valueReference="33" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="0"/>
    <Float64 name="R33" valueReference="34" description="Entry of R_b^i, body to inertial axes (from the plant)" causality="input" variability="continuous" unit="1" start="1"/>
    <Float64 name="omega_x" valueReference="35" description="Angular velocity, body x (from the plant)" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0"/>
    <Float64 name="omega_y" valueReference="36" description="Angular velocity, body y (from the plant)" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0"/>
    <Float64 name="omega_z" valueReference="37" description="Angular velocity, body z (from the plant)" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0"/>
    <Float64 name="x_ref" valueReference="38" description="Position setpoint, inertial x" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="y_ref" valueReference="39" description="Position setpoint, inertial y" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="z_ref" valueReference="40" description="Position setpoint, inertial z" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="yaw_ref" valueReference="41" description="Yaw setpoint: the Z-X-Y Euler angle alpha of the plant" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="F1" valueReference="50" description="Thrust of rotor 1" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="F2" valueReference="51" description="Thrust of rotor 2" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="F3" valueReference="52" description="Thrust of rotor 3" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="F4" valueReference="53" description="Thrust of rotor 4" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="T1" valueReference="54" description="Reaction torque of rotor 1, k_M / k_F F1" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="T2" valueReference="55" description="Reaction torque of rotor 2, k_M / k_F F2" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="T3" valueReference="56" description="Reaction torque of rotor 3, k_M / k_F F3" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="T4" valueReference="57" description="Reaction torque of rotor 4, k_M / k_F F4" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Enumeration name="solver" valueReference="1000000000" description="Integrator inside fmi3DoStep; the adaptive ones keep the local error below the experiment&apos;s relative tolerance (fmi3EnterInitializationMode, else the DefaultExperiment tolerance) times (nominal + |x|) of each state" causality="parameter" variability="fixed" initial="exact" declaredType="Solver" start="4"/>
    <Float64 name="fixed_step" valueReference="1000000001" description="Largest internal step of the fixed-step method (rk4), shortened to land exactly on each communication point; must be finite and &gt; 0" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="50" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="51" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="52" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="53" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="54" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="55" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="56" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="57" dependencies="20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="50" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="51" dependencies="0 1 2 3 5 6 7 8 9 10 11 12 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="52" dependencies="0 1 2 3 5 6 7 8 9 10 11 12 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="53" dependencies="0 1 2 3 5 6 7 8 9 10 11 12 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="54" dependencies="0 1 2 3 4 5 6 7 8 9 10 11 12 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="55" dependencies="0 1 2 3 5 6 7 8 9 10 11 12 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="56" dependencies="0 1 2 3 5 6 7 8 9 10 11 12 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="57" dependencies="0 1 2 3 5 6 7 8 9 10 11 12 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 37 38 39 40 41" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
