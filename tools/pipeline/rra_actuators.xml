<?xml version="1.0" encoding="UTF-8" ?>
<!-- RRA actuators of the lifting fixture models (msk-rra, tools/pipeline RRA=1), as
     OpenSim's gait2354_RRA_Actuators.xml sets them up: residual forces (FX, FY, FZ, in
     ground, at the pelvis mass centre) and moments (MX, MY, MZ, in ground) with small
     optimal forces so that the tracking pays for them (1 N for the forces, a quarter of
     gait2354's: the plates and hand loads of these trials disagree with the marker
     kinematics by 2 to 6 % of body weight, and the tracking should move the pelvis
     rather than keep that residual; 10 N m for the moments, five times gait2354's, so
     that the lumbar chain tracks within a degree instead of paying for the moments),
     and a coordinate actuator on
     every independent coordinate below the pelvis (the lumbar levels above L5/S1
     follow it through the model's couplers). -->
<OpenSimDocument Version="40000">
	<ForceSet name="lifting_RRA">
		<objects>
			<PointActuator name="FX">
				<body>pelvis</body>
				<point>-0.06873611111111111 -0.007366825419618361 0</point>
				<point_is_global>false</point_is_global>
				<direction>1 0 0</direction>
				<force_is_global>true</force_is_global>
				<optimal_force>1</optimal_force>
			</PointActuator>
			<PointActuator name="FY">
				<body>pelvis</body>
				<point>-0.06873611111111111 -0.007366825419618361 0</point>
				<point_is_global>false</point_is_global>
				<direction>0 1 0</direction>
				<force_is_global>true</force_is_global>
				<optimal_force>1</optimal_force>
			</PointActuator>
			<PointActuator name="FZ">
				<body>pelvis</body>
				<point>-0.06873611111111111 -0.007366825419618361 0</point>
				<point_is_global>false</point_is_global>
				<direction>0 0 1</direction>
				<force_is_global>true</force_is_global>
				<optimal_force>1</optimal_force>
			</PointActuator>
			<TorqueActuator name="MX">
				<bodyA>pelvis</bodyA>
				<bodyB>ground</bodyB>
				<torque_is_global>true</torque_is_global>
				<axis>1 0 0</axis>
				<optimal_force>10</optimal_force>
			</TorqueActuator>
			<TorqueActuator name="MY">
				<bodyA>pelvis</bodyA>
				<bodyB>ground</bodyB>
				<torque_is_global>true</torque_is_global>
				<axis>0 1 0</axis>
				<optimal_force>10</optimal_force>
			</TorqueActuator>
			<TorqueActuator name="MZ">
				<bodyA>pelvis</bodyA>
				<bodyB>ground</bodyB>
				<torque_is_global>true</torque_is_global>
				<axis>0 0 1</axis>
				<optimal_force>10</optimal_force>
			</TorqueActuator>
			<CoordinateActuator name="L5_S1_FE">
				<coordinate>L5_S1_FE</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="L5_S1_LB">
				<coordinate>L5_S1_LB</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="L5_S1_AR">
				<coordinate>L5_S1_AR</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_flexion_r">
				<coordinate>hip_flexion_r</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_adduction_r">
				<coordinate>hip_adduction_r</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_rotation_r">
				<coordinate>hip_rotation_r</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="knee_angle_r">
				<coordinate>knee_angle_r</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="ankle_angle_r">
				<coordinate>ankle_angle_r</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="arm_flex_r">
				<coordinate>arm_flex_r</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="arm_add_r">
				<coordinate>arm_add_r</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="arm_rot_r">
				<coordinate>arm_rot_r</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="elbow_flex_r">
				<coordinate>elbow_flex_r</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="wrist_dev_r">
				<coordinate>wrist_dev_r</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_flexion_l">
				<coordinate>hip_flexion_l</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_adduction_l">
				<coordinate>hip_adduction_l</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="hip_rotation_l">
				<coordinate>hip_rotation_l</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="knee_angle_l">
				<coordinate>knee_angle_l</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="ankle_angle_l">
				<coordinate>ankle_angle_l</coordinate>
				<optimal_force>300</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="arm_flex_l">
				<coordinate>arm_flex_l</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="arm_add_l">
				<coordinate>arm_add_l</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="arm_rot_l">
				<coordinate>arm_rot_l</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="elbow_flex_l">
				<coordinate>elbow_flex_l</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
			<CoordinateActuator name="wrist_dev_l">
				<coordinate>wrist_dev_l</coordinate>
				<optimal_force>100</optimal_force>
			</CoordinateActuator>
		</objects>
		<groups />
	</ForceSet>
</OpenSimDocument>
