<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<InverseKinematicsTool name="subject">
		<model_file>model.osim</model_file>
		<time_range>0.4</time_range>
	</InverseKinematicsTool>
</OpenSimDocument>
