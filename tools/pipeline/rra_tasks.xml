<?xml version="1.0" encoding="UTF-8" ?>
<!-- RRA tracking tasks of the lifting fixture models: gait2354_RRA_Tasks.xml's gains
     (kp 100, kv 20) and weights (pelvis tilt 1000, list 500, rotation 100, translations
     20, joints and arms 20, lumbar 50) on every independent coordinate. -->
<OpenSimDocument Version="30000">
	<CMC_TaskSet name="lifting_RRA">
		<objects>
			<CMC_Joint name="pelvis_tilt">
				<on>true</on>
				<weight>1000</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>pelvis_tilt</coordinate>
			</CMC_Joint>
			<CMC_Joint name="pelvis_list">
				<on>true</on>
				<weight>500</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>pelvis_list</coordinate>
			</CMC_Joint>
			<CMC_Joint name="pelvis_rotation">
				<on>true</on>
				<weight>100</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>pelvis_rotation</coordinate>
			</CMC_Joint>
			<CMC_Joint name="pelvis_tx">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>pelvis_tx</coordinate>
			</CMC_Joint>
			<CMC_Joint name="pelvis_ty">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>pelvis_ty</coordinate>
			</CMC_Joint>
			<CMC_Joint name="pelvis_tz">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>pelvis_tz</coordinate>
			</CMC_Joint>
			<CMC_Joint name="L5_S1_FE">
				<on>true</on>
				<weight>50</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>L5_S1_FE</coordinate>
			</CMC_Joint>
			<CMC_Joint name="L5_S1_LB">
				<on>true</on>
				<weight>50</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>L5_S1_LB</coordinate>
			</CMC_Joint>
			<CMC_Joint name="L5_S1_AR">
				<on>true</on>
				<weight>50</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>L5_S1_AR</coordinate>
			</CMC_Joint>
			<CMC_Joint name="hip_flexion_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>hip_flexion_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="hip_adduction_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>hip_adduction_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="hip_rotation_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>hip_rotation_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="knee_angle_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>knee_angle_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="ankle_angle_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>ankle_angle_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="arm_flex_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>arm_flex_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="arm_add_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>arm_add_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="arm_rot_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>arm_rot_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="elbow_flex_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>elbow_flex_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="wrist_dev_r">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>wrist_dev_r</coordinate>
			</CMC_Joint>
			<CMC_Joint name="hip_flexion_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>hip_flexion_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="hip_adduction_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>hip_adduction_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="hip_rotation_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>hip_rotation_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="knee_angle_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>knee_angle_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="ankle_angle_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>ankle_angle_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="arm_flex_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>arm_flex_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="arm_add_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>arm_add_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="arm_rot_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>arm_rot_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="elbow_flex_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>elbow_flex_l</coordinate>
			</CMC_Joint>
			<CMC_Joint name="wrist_dev_l">
				<on>true</on>
				<weight>20</weight>
				<active>true false false</active>
				<kp>100 1 1</kp>
				<kv>20 1 1</kv>
				<coordinate>wrist_dev_l</coordinate>
			</CMC_Joint>
		</objects>
	</CMC_TaskSet>
</OpenSimDocument>
