<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<ExternalLoads name="loads">
		<objects>
			<ExternalForce name="RightForce">
				<applied_to_body>calcn_r</applied_to_body>
		</objects>
		<datafile>grf.mot</datafile>
	</ExternalLoads>
</OpenSimDocument>
